; Rearrangement in the VKC encoding (paper Fig. 4b): the base, the arm and the held object form one chain.
(define (domain rearrange-vkc)
  (:requirements :strips :typing :negative-preconditions)
  (:types object location chain)
  (:predicates (at ?o - object ?l - location) (occupied ?l - location)
               (holding ?v - chain ?o - object) (free ?v - chain))
  (:action pick-vkc
    :parameters (?o - object ?l - location ?v - chain)
    :precondition (and (at ?o ?l) (free ?v))
    :effect (and (holding ?v ?o) (not (at ?o ?l)) (not (occupied ?l)) (not (free ?v))))
  (:action place-vkc
    :parameters (?o - object ?l - location ?v - chain)
    :precondition (and (holding ?v ?o) (not (occupied ?l)))
    :effect (and (at ?o ?l) (occupied ?l) (free ?v) (not (holding ?v ?o)))))
