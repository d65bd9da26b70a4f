(define (problem rearrange-conventional-3) (:domain rearrange-conventional)
  (:objects ball_1 ball_2 ball_3 - object table_1 table_2 table_3 table_4 - location
            anchor_0 anchor_1 anchor_2 anchor_3 anchor_4 - base arm - manipulator)
  (:init (free arm) (at-base anchor_0)
         (reachable table_1 anchor_1) (reachable table_2 anchor_2) (reachable table_3 anchor_3) (reachable table_4 anchor_4)
         (at ball_1 table_1) (at ball_2 table_2) (at ball_3 table_3) (occupied table_1) (occupied table_2) (occupied table_3))
  (:goal (and (at ball_1 table_2) (at ball_2 table_3) (at ball_3 table_1))))
