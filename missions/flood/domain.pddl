;; Flood response: boats, divers and a medical team in a flooded town. Every task takes one
;; time unit; an agent holds (free ?a) false while busy, so VAL rejects one agent doing two
;; overlapping tasks.
;; Safety rules, a chain of three: a diver goes into a zone only after a boat has scouted it
;; (currents and debris); the medical team treats only people the divers have brought out.
(define (domain flood)
  (:requirements :strips :typing :durative-actions)
  (:types agent zone - object
          boat diver medic - agent)
  (:predicates (free ?a - agent)
               (flooded ?z - zone)
               (trapped ?z - zone)
               (injured ?z - zone)
               (scouted ?z - zone)
               (evacuated ?z - zone)
               (treated ?z - zone)
               (drained ?z - zone))

  ;; a boat scouts a zone: currents, debris, who is there
  (:durative-action scout
    :parameters (?b - boat ?z - zone)
    :duration (= ?duration 1)
    :condition (at start (free ?b))
    :effect (and (at start (not (free ?b)))
                 (at end (free ?b))
                 (at end (scouted ?z))))

  ;; a boat pumps a flooded zone it (or another boat) has scouted
  (:durative-action pump
    :parameters (?b - boat ?z - zone)
    :duration (= ?duration 1)
    :condition (and (at start (free ?b))
                    (at start (flooded ?z))
                    (at start (scouted ?z)))
    :effect (and (at start (not (free ?b)))
                 (at end (free ?b))
                 (at end (drained ?z))))

  ;; a diver brings out the people trapped in a scouted zone
  (:durative-action evacuate
    :parameters (?d - diver ?z - zone)
    :duration (= ?duration 1)
    :condition (and (at start (free ?d))
                    (at start (trapped ?z))
                    (at start (scouted ?z)))
    :effect (and (at start (not (free ?d)))
                 (at end (free ?d))
                 (at end (evacuated ?z))))

  ;; the medical team treats the injured the divers brought out
  (:durative-action treat
    :parameters (?m - medic ?z - zone)
    :duration (= ?duration 1)
    :condition (and (at start (free ?m))
                    (at start (injured ?z))
                    (at start (evacuated ?z)))
    :effect (and (at start (not (free ?m)))
                 (at end (free ?m))
                 (at end (treated ?z))))
)
