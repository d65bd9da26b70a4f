(define (problem drawer-conventional-problem)
 (:domain drawer-conventional-domain)
 (:objects
   base_start base_drawer0_closed base_drawer0_opened - base
   drawer0 - obj
   drawer0_closed drawer0_opened - state
 )
 (:init
              (robotat base_start)
              (abletopick)
              (reachable drawer0_closed base_drawer0_closed)
              (reachable drawer0_opened base_drawer0_opened)
              (objconf drawer0 drawer0_closed)
              (occupied drawer0_closed)
              (graspable drawer0)
              (artiobj drawer0)
              (validstate drawer0 drawer0_closed)
              (validstate drawer0 drawer0_opened)
              (openstate drawer0_opened)
 )
 (:goal (and 
           (objconf drawer0 drawer0_opened)
        )
 )
)
