;; Two Walls: two independent target walls, each with two rows (row 1 against the wall,
;; row 2 in front of it). A row can be filled or emptied only while the row in front is empty.
;; The walls do not interact, so each plan step holds one action per wall: two swarm groups.
(define (domain two-walls)
  (:requirements :strips :typing)
  (:types brick)
  (:predicates
    (north1-empty)
    (north1-contains ?item - brick)
    (north2-empty)
    (north2-contains ?item - brick)
    (south1-empty)
    (south1-contains ?item - brick)
    (south2-empty)
    (south2-contains ?item - brick))

  (:action fill-north1
    :parameters (?item - brick)
    :precondition (and (north1-empty) (north2-empty))
    :effect (and (not (north1-empty)) (north1-contains ?item)))

  (:action fill-north2
    :parameters (?item - brick)
    :precondition (and (north2-empty))
    :effect (and (not (north2-empty)) (north2-contains ?item)))

  (:action fill-south1
    :parameters (?item - brick)
    :precondition (and (south1-empty) (south2-empty))
    :effect (and (not (south1-empty)) (south1-contains ?item)))

  (:action fill-south2
    :parameters (?item - brick)
    :precondition (and (south2-empty))
    :effect (and (not (south2-empty)) (south2-contains ?item)))

  (:action empty-north1
    :parameters (?item - brick)
    :precondition (and (north1-contains ?item) (north2-empty))
    :effect (and (north1-empty) (not (north1-contains ?item))))

  (:action empty-north2
    :parameters (?item - brick)
    :precondition (and (north2-contains ?item))
    :effect (and (north2-empty) (not (north2-contains ?item))))

  (:action empty-south1
    :parameters (?item - brick)
    :precondition (and (south1-contains ?item) (south2-empty))
    :effect (and (south1-empty) (not (south1-contains ?item))))

  (:action empty-south2
    :parameters (?item - brick)
    :precondition (and (south2-contains ?item))
    :effect (and (south2-empty) (not (south2-contains ?item))))
)
