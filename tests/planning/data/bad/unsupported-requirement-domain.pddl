(define (domain oops)
  (:requirements :strips
                 :conditional-effects)
  (:predicates (p)))
