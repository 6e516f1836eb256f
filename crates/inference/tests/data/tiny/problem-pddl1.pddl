;; The tiny rescue with a degraded problem: no robot r2, no patient in A.
(define (problem tiny-pddl1) (:domain rescue)
  (:objects r1 - robot m1 - medic a b - room)
  (:init (free r1) (free m1))
  (:goal (and (inspected a) (inspected b))))
