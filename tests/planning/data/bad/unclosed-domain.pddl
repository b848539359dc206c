(define (domain oops)
  (:requirements :strips)
  (:predicates (p))
  (:action a
    :parameters ()
    :effect (and (p))
