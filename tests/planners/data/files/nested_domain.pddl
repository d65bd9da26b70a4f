; A container placed Opened makes its inside reachable, placed Closed makes it unreachable: the
; conditional effects sit under forall inside an outer when (the shape unified-planning 1.3.0 misreads).
(define (domain Nested-When)
  (:requirements :adl :typing)
  (:types Thing Space - object State)
  (:constants Opened Closed - State)
  (:predicates (Holding ?o - Thing) (HandEmpty) (ArtiObj ?o - Thing) (Unlatched ?o - Thing)
               (ContainSpace ?o - Thing ?r - Space) (FreeHandReachable ?r - Space)
               (In ?i - Thing ?r - Space) (Placed ?o - Thing ?s - State))
  (:action Unlatch
    :parameters (?o - Thing)
    :precondition (and (Holding ?o) (ArtiObj ?o) (not (Unlatched ?o)))
    :effect (Unlatched ?o))
  (:action Place
    :parameters (?o - Thing ?s - State)
    :precondition (and (Holding ?o) (imply (= ?s Opened) (Unlatched ?o)))
    :effect (and (not (Holding ?o)) (HandEmpty) (Placed ?o ?s)
                 (when (and (ArtiObj ?o) (= ?s Opened))
                       (forall (?room - Space)
                               (when (ContainSpace ?o ?room) (FreeHandReachable ?room))))
                 (when (and (ArtiObj ?o) (= ?s Closed))
                       (forall (?room - Space)
                               (when (ContainSpace ?o ?room) (not (FreeHandReachable ?room)))))))
  (:action TakeOut
    :parameters (?i - Thing ?r - Space)
    :precondition (and (HandEmpty) (In ?i ?r) (FreeHandReachable ?r))
    :effect (and (Holding ?i) (not (HandEmpty)) (not (In ?i ?r)))))
