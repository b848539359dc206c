(define (domain oops)
  (:requirements :strips)
  (:predicates (at ?x) (free ?x))
  (:action go
    :parameters (?x)
    :precondition (and (free ?x)
                       (at-robot ?x))
    :effect (at ?x)))
