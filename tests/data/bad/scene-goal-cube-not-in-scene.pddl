; The default tabletop scene: four cubes, red on blue, green and yellow on the table.
; Goal: one tower yellow-green-blue-red (red at the bottom).
(define (problem scene-default)
  (:domain blocksworld)
  (:objects red green blue yellow magenta - block)
  (:init (handempty)
    (on-table blue) (on red blue) (clear red)
    (on-table green) (clear green)
    (on-table yellow) (clear yellow))
  (:goal (and (on magenta red) (on-table red) (on blue red) (on green blue) (on yellow green))))
