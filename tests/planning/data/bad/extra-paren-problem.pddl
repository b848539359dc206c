(define (problem oops) (:domain gripper)
  (:objects rooma roomb - room)
  (:init (at-robby rooma)))
  (:goal (at-robby roomb)))
