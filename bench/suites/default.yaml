# The default suite of `geosem bench` (embedded in the binary).
#
# 200 episodes: the five embedded worlds (their own start pose plus 7 drawn
# ones) and 80 generated worlds (geosem-sim's generator, its own placement
# model: adapters/sim/generate/placement.yaml), 40 houses and 40 office
# floors of 3 to 10 rooms, two start poses each. A generated world is
# `geosem world generate --seed S --kind K --rooms R`: re-run any episode by
# hand. Start poses are free points of the 0.25 m grid, yaw a multiple of
# 90 degrees, at least `min_shortest` metres of lattice path from a pose
# where the target counts as found, preferably in another room.
name: default
seed: 1
max_steps: 500
min_shortest: 1.5
entries:
  - { world: paper-office, world_start: true, starts: 7 }
  - { world: paper-cup, world_start: true, starts: 7 }
  - { world: house-1, world_start: true, starts: 7 }
  - { world: house-2, world_start: true, starts: 7 }
  - { world: house-3, world_start: true, starts: 7 }
  - { generate: { kind: house, seeds: [1, 40], rooms: [3, 10] }, starts: 2 }
  - { generate: { kind: office, seeds: [1, 40], rooms: [3, 10] }, starts: 2 }
