(define (problem features-1) (:domain features)
  (:objects r1 r2 r3 - room box key - item)
  (:init (at-robot r1) (connected r1 r2) (connected r3 r2) (in box r2) (in key r3))
  (:goal (and (in box r3) (in key r1) (clean r2) (not (carrying box)))))
