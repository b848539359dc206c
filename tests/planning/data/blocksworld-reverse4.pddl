;; Reverse a tower of four: A on B on C on D -> D on C on B on A.
(define (problem reverse4)
  (:domain blocksworld)
  (:objects a b c d)
  (:init (clear a) (on a b) (on b c) (on c d) (ontable d) (handempty))
  (:goal (and (on d c) (on c b) (on b a))))
