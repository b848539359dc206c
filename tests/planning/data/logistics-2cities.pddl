;; Two cities with a post office and an airport each; two packages cross over.
(define (problem logistics-2cities)
  (:domain logistics)
  (:objects c1 c2 - city
            p1 p2 - package
            t1 t2 - truck
            plane - airplane
            po1 po2 - location
            ap1 ap2 - airport)
  (:init (in-city po1 c1) (in-city ap1 c1) (in-city po2 c2) (in-city ap2 c2)
         (at t1 po1) (at t2 po2) (at plane ap1)
         (at p1 po1) (at p2 po2))
  (:goal (and (at p1 po2) (at p2 po1))))
