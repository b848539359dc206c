(define (domain oops)
  (:requirements :strips)
  (:predicates (at ?x))
  (:action go
    :parameters (?x)
    :precondition (at ?x)
    :effect (at ?y)))
