;; Brick Layering from the empty target: red against the wall, then yellow, green, white.
(define (problem brick-layering-empty)
  (:domain brick-layering)
  (:objects red-brick yellow-brick green-brick white-brick - brick)
  (:init (area1-empty) (area2-empty) (area3-empty) (area4-empty))
  (:goal (and (area1-contains red-brick)
              (area2-contains yellow-brick)
              (area3-contains green-brick)
              (area4-contains white-brick))))
