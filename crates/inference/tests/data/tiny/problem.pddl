;; A tiny rescue: two rooms, two robots, one medical crew; a patient in A.
(define (problem tiny) (:domain rescue)
  (:objects r1 r2 - robot m1 - medic a b - room)
  (:init (free r1) (free r2) (free m1) (has-patient a))
  (:goal (and (inspected a) (inspected b) (assessed a))))
