;; Pigeons go into holes, one pigeon per hole; negative preconditions keep holes single.
(define (domain pigeonhole)
  (:requirements :strips :typing :negative-preconditions)
  (:types pigeon hole)
  (:predicates (in ?p - pigeon ?h - hole) (placed ?p - pigeon) (occupied ?h - hole))
  (:action place
    :parameters (?p - pigeon ?h - hole)
    :precondition (and (not (placed ?p)) (not (occupied ?h)))
    :effect (and (in ?p ?h) (placed ?p) (occupied ?h))))
