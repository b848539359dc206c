;; The Sussman anomaly: C on A, B on the table; goal A on B on C.
(define (problem sussman)
  (:domain blocksworld)
  (:objects a b c)
  (:init (clear c) (on c a) (ontable a) (clear b) (ontable b) (handempty))
  (:goal (and (on a b) (on b c))))
