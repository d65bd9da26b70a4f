(define (problem rearrange-m2-s0-vkc-problem)
 (:domain rearrange-m2-s0-vkc-domain)
 (:objects
   ball_1 ball_2 - obj
   table_1 table_2 table_3 - state
   vkc - chain
 )
 (:init
              (free vkc)
              (objconf ball_1 table_3)
              (occupied table_3)
              (graspable ball_1 vkc)
              (rigidobj ball_1)
              (objconf ball_2 table_1)
              (occupied table_1)
              (graspable ball_2 vkc)
              (rigidobj ball_2)
 )
 (:goal (and 
           (objconf ball_1 table_3)
           (objconf ball_2 table_2)
        )
 )
)
