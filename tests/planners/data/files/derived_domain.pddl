; Derived predicates: a room is lit when one of its lamps is on; the goal asks for lit rooms.
(define (domain lit-rooms)
  (:requirements :strips :typing :derived-predicates :negative-preconditions)
  (:types room lamp)
  (:predicates (on ?l - lamp) (in ?l - lamp ?r - room) (lit ?r - room) (broken ?l - lamp))
  (:derived (lit ?r - room) (exists (?l - lamp) (and (in ?l ?r) (on ?l))))
  (:action switch-on
    :parameters (?l - lamp)
    :precondition (and (not (on ?l)) (not (broken ?l)))
    :effect (on ?l)))
