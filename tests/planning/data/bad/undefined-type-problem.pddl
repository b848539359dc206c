(define (problem oops) (:domain gripper)
  (:objects rooma roomb - room
            box1 - box)
  (:init (at-robby rooma))
  (:goal (at-robby roomb)))
