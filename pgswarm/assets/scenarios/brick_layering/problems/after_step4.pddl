;; Brick Layering adaptability (Schader & Luke, experiment 3): after plan step 4 (all four layers laid),
;; the red layer is removed from area1 and its bricks go back to the field.
(define (problem brick-layering-after-step4)
  (:domain brick-layering)
  (:objects red-brick yellow-brick green-brick white-brick - brick)
  (:init (area1-empty) (area2-contains yellow-brick) (area3-contains green-brick)
         (area4-contains white-brick))
  (:goal (and (area1-contains red-brick)
              (area2-contains yellow-brick)
              (area3-contains green-brick)
              (area4-contains white-brick))))
