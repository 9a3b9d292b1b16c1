; Valet parking on a line of bays: negative preconditions, equality and action costs.
; Driving costs the distance between bays; a car may not drive into an occupied
; or a reserved bay, but the valet may (at a fixed cost of 10).
(define (domain parking)
  (:requirements :strips :typing :negative-preconditions :equality :action-costs)
  (:types car bay)
  (:predicates (parked ?c - car ?b - bay) (occupied ?b - bay) (reserved ?b - bay))
  (:functions (total-cost) - number (distance ?from - bay ?to - bay) - number)
  (:action drive
    :parameters (?c - car ?from - bay ?to - bay)
    :precondition (and (parked ?c ?from) (not (occupied ?to)) (not (= ?from ?to)) (not (reserved ?to)))
    :effect (and (not (parked ?c ?from)) (not (occupied ?from)) (parked ?c ?to) (occupied ?to)
                 (increase (total-cost) (distance ?from ?to))))
  (:action valet-move
    :parameters (?c - car ?from - bay ?to - bay)
    :precondition (and (parked ?c ?from) (not (occupied ?to)) (not (= ?from ?to)))
    :effect (and (not (parked ?c ?from)) (not (occupied ?from)) (parked ?c ?to) (occupied ?to)
                 (increase (total-cost) 10))))
