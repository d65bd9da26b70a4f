(define (problem door-conventional-problem)
 (:domain door-conventional-domain)
 (:objects
   base_start base_door_north_closed base_door_north_opened - base
   door_north - obj
   door_north_closed door_north_opened - state
 )
 (:init
              (robotat base_start)
              (abletopick)
              (reachable door_north_closed base_door_north_closed)
              (reachable door_north_opened base_door_north_opened)
              (objconf door_north door_north_closed)
              (occupied door_north_closed)
              (graspable door_north)
              (artiobj door_north)
              (validstate door_north door_north_closed)
              (validstate door_north door_north_opened)
              (openstate door_north_opened)
 )
 (:goal (and 
           (objconf door_north door_north_opened)
        )
 )
)
