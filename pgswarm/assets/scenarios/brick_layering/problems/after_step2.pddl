;; Brick Layering adaptability (Schader & Luke, experiment 3): after plan step 2 (red and yellow laid),
;; the red layer is removed from area1 and its bricks go back to the field.
(define (problem brick-layering-after-step2)
  (:domain brick-layering)
  (:objects red-brick yellow-brick green-brick white-brick - brick)
  (:init (area1-empty) (area2-contains yellow-brick) (area3-empty) (area4-empty))
  (:goal (and (area1-contains red-brick)
              (area2-contains yellow-brick)
              (area3-contains green-brick)
              (area4-contains white-brick))))
