; Rearrangement in the conventional encoding (paper Fig. 4c): base poses, move, reachability.
(define (domain rearrange-conventional)
  (:requirements :strips :typing :negative-preconditions)
  (:types object location base manipulator)
  (:predicates (at ?o - object ?l - location) (occupied ?l - location) (at-base ?b - base)
               (reachable ?l - location ?b - base) (holding ?a - manipulator ?o - object) (free ?a - manipulator))
  (:action move
    :parameters (?from ?to - base)
    :precondition (and (at-base ?from))
    :effect (and (at-base ?to) (not (at-base ?from))))
  (:action pick
    :parameters (?o - object ?l - location ?a - manipulator ?b - base)
    :precondition (and (at ?o ?l) (free ?a) (at-base ?b) (reachable ?l ?b))
    :effect (and (holding ?a ?o) (not (at ?o ?l)) (not (occupied ?l)) (not (free ?a))))
  (:action place
    :parameters (?o - object ?l - location ?a - manipulator ?b - base)
    :precondition (and (holding ?a ?o) (not (occupied ?l)) (at-base ?b) (reachable ?l ?b))
    :effect (and (at ?o ?l) (occupied ?l) (free ?a) (not (holding ?a ?o)))))
