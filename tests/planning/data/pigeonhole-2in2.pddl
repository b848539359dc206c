;; Two pigeons, two holes: one step of two parallel placements.
(define (problem pigeonhole-2in2)
  (:domain pigeonhole)
  (:objects p1 p2 - pigeon h1 h2 - hole)
  (:init)
  (:goal (and (placed p1) (placed p2))))
