(define (problem rearrange-m2-s0-conventional-problem)
 (:domain rearrange-m2-s0-conventional-domain)
 (:objects
   base_start base_table_1 base_table_2 base_table_3 - base
   ball_1 ball_2 - obj
   table_1 table_2 table_3 - state
 )
 (:init
              (robotat base_start)
              (abletopick)
              (reachable table_1 base_table_1)
              (reachable table_2 base_table_2)
              (reachable table_3 base_table_3)
              (objconf ball_1 table_3)
              (occupied table_3)
              (graspable ball_1)
              (rigidobj ball_1)
              (objconf ball_2 table_1)
              (occupied table_1)
              (graspable ball_2)
              (rigidobj ball_2)
 )
 (:goal (and 
           (objconf ball_1 table_3)
           (objconf ball_2 table_2)
        )
 )
)
