;; Six zones of a flooded town: north, south, east, west, the mill and the school. People
;; trapped in the mill, the school and the east; injured among them in the school and the
;; east. Water to pump in the north, the mill and the west.
(define (problem flood-6)
  (:domain flood)
  (:objects boat_one boat_two - boat
            diver_one diver_two - diver
            medic_team - medic
            north south east west mill school - zone)
  (:init (free boat_one) (free boat_two)
         (free diver_one) (free diver_two)
         (free medic_team)
         (trapped mill) (trapped school) (trapped east)
         (injured school) (injured east)
         (flooded north) (flooded mill) (flooded west))
  (:goal (and (scouted north) (scouted south) (scouted east)
              (scouted west) (scouted mill) (scouted school)
              (evacuated mill) (evacuated school) (evacuated east)
              (treated school) (treated east)
              (drained north) (drained mill) (drained west)))
)
