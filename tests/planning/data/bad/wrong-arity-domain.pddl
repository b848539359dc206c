(define (domain oops)
  (:requirements :strips :typing)
  (:types ball room)
  (:predicates (at ?b - ball ?r - room))
  (:action vanish
    :parameters (?b - ball ?r - room)
    :precondition (at ?b ?r)
    :effect (not (at ?b))))
