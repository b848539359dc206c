(define (problem oops) (:domain gripper)
  (:objects rooma roomb - room ball1 - ball
            left right - gripper
            ball1 - ball)
  (:init (at-robby rooma))
  (:goal (at-robby roomb)))
