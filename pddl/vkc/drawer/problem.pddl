(define (problem drawer-vkc-problem)
 (:domain drawer-vkc-domain)
 (:objects
   drawer0 - obj
   drawer0_closed drawer0_opened - state
   vkc - chain
 )
 (:init
              (free vkc)
              (objconf drawer0 drawer0_closed)
              (occupied drawer0_closed)
              (graspable drawer0 vkc)
              (artiobj drawer0)
              (validstate drawer0 drawer0_closed)
              (validstate drawer0 drawer0_opened)
 )
 (:goal (and 
           (objconf drawer0 drawer0_opened)
        )
 )
)
