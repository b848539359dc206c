;; Two Walls from empty rows: red and yellow on the north wall, green and white on the south.
(define (problem two-walls-empty)
  (:domain two-walls)
  (:objects red-brick yellow-brick green-brick white-brick - brick)
  (:init (north1-empty) (north2-empty) (south1-empty) (south2-empty))
  (:goal (and (north1-contains red-brick) (north2-contains yellow-brick)
              (south1-contains green-brick) (south2-contains white-brick))))
