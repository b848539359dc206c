;; Three pigeons, two holes: any two pigeons fit (so no pairwise mutex stops the goal once the
;; graph levels off), all three never do. Only the nogood termination test proves it.
(define (problem pigeonhole-3in2)
  (:domain pigeonhole)
  (:objects p1 p2 p3 - pigeon h1 h2 - hole)
  (:init)
  (:goal (and (placed p1) (placed p2) (placed p3))))
