;; DEGRADED problem: the second boat deleted, and the injured in the east.
;; (The east still has people trapped, to be evacuated.)
(define (problem flood-6-degraded)
  (:domain flood)
  (:objects boat_one - boat
            diver_one diver_two - diver
            medic_team - medic
            north south east west mill school - zone)
  (:init (free boat_one)
         (free diver_one) (free diver_two)
         (free medic_team)
         (trapped mill) (trapped school) (trapped east)
         (injured school)
         (flooded north) (flooded mill) (flooded west))
  (:goal (and (scouted north) (scouted south) (scouted east)
              (scouted west) (scouted mill) (scouted school)
              (evacuated mill) (evacuated school) (evacuated east)
              (treated school)
              (drained north) (drained mill) (drained west)))
)
