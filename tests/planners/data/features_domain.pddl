; Uses every feature the width-search front end compiles away: negative preconditions, equality,
; disjunction, implication, existential and universal conditions, conditional and forall effects.
(define (domain features)
  (:requirements :adl)
  (:types room item)
  (:predicates (at-robot ?r - room) (connected ?a ?b - room) (in ?i - item ?r - room)
               (carrying ?i - item) (lit ?r - room) (visited ?r - room) (clean ?r - room))
  (:action move
    :parameters (?from ?to - room)
    :precondition (and (at-robot ?from) (not (= ?from ?to)) (or (connected ?from ?to) (connected ?to ?from)))
    :effect (and (at-robot ?to) (not (at-robot ?from)) (visited ?to)
                 (when (not (lit ?to)) (lit ?to))))
  (:action pick
    :parameters (?i - item ?r - room)
    :precondition (and (at-robot ?r) (in ?i ?r) (imply (not (lit ?r)) (visited ?r))
                       (not (exists (?j - item) (carrying ?j))))
    :effect (and (carrying ?i) (not (in ?i ?r))))
  (:action drop
    :parameters (?i - item ?r - room)
    :precondition (and (at-robot ?r) (carrying ?i))
    :effect (and (in ?i ?r) (not (carrying ?i))))
  (:action sweep
    :parameters (?r - room)
    :precondition (and (at-robot ?r) (forall (?i - item) (not (in ?i ?r))))
    :effect (and (clean ?r) (forall (?i - item) (when (carrying ?i) (clean ?r))))))
