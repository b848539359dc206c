;; Brick Layering (Schader & Luke). Four target areas in rows against a wall: area1 is
;; nearest the wall, area4 nearest the field. An area can be filled or emptied only while
;; every area in front of it (higher number, nearer the field) is empty.
(define (domain brick-layering)
  (:requirements :strips :typing)
  (:types brick)
  (:predicates
    (area1-empty)
    (area1-contains ?item - brick)
    (area2-empty)
    (area2-contains ?item - brick)
    (area3-empty)
    (area3-contains ?item - brick)
    (area4-empty)
    (area4-contains ?item - brick))

  (:action fill-area1
    :parameters (?item - brick)
    :precondition (and (area1-empty) (area2-empty) (area3-empty) (area4-empty))
    :effect (and (not (area1-empty)) (area1-contains ?item)))

  (:action fill-area2
    :parameters (?item - brick)
    :precondition (and (area2-empty) (area3-empty) (area4-empty))
    :effect (and (not (area2-empty)) (area2-contains ?item)))

  (:action fill-area3
    :parameters (?item - brick)
    :precondition (and (area3-empty) (area4-empty))
    :effect (and (not (area3-empty)) (area3-contains ?item)))

  (:action fill-area4
    :parameters (?item - brick)
    :precondition (and (area4-empty))
    :effect (and (not (area4-empty)) (area4-contains ?item)))

  (:action empty-area1
    :parameters (?item - brick)
    :precondition (and (area1-contains ?item) (area2-empty) (area3-empty) (area4-empty))
    :effect (and (area1-empty) (not (area1-contains ?item))))

  (:action empty-area2
    :parameters (?item - brick)
    :precondition (and (area2-contains ?item) (area3-empty) (area4-empty))
    :effect (and (area2-empty) (not (area2-contains ?item))))

  (:action empty-area3
    :parameters (?item - brick)
    :precondition (and (area3-contains ?item) (area4-empty))
    :effect (and (area3-empty) (not (area3-contains ?item))))

  (:action empty-area4
    :parameters (?item - brick)
    :precondition (and (area4-contains ?item))
    :effect (and (area4-empty) (not (area4-contains ?item))))
)
