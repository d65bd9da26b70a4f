(define (problem door-vkc-problem)
 (:domain door-vkc-domain)
 (:objects
   door_north - obj
   door_north_closed door_north_opened - state
   vkc - chain
 )
 (:init
              (free vkc)
              (objconf door_north door_north_closed)
              (occupied door_north_closed)
              (graspable door_north vkc)
              (artiobj door_north)
              (validstate door_north door_north_closed)
              (validstate door_north door_north_opened)
 )
 (:goal (and 
           (objconf door_north door_north_opened)
        )
 )
)
