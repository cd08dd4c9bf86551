# The wide suite of `geosem bench` (embedded; `geosem bench --suite wide`,
# or beside the default one: `--suite default --suite wide`).
#
# Worlds unlike the default suite's, with the properties of buildings the
# project was not tuned on: exactly one instance of the target in each world;
# targets most often on shelving units and cabinets 0.6 to 0.96 m high, set
# back from the front edge, the rest on tables, counters, sinks, beds and
# sofas; apartments whose rooms open door to door (a spanning tree of doors
# plus a few more doors or openings, no corridor) and corridor floors of 5
# to 12 rooms along one or both sides of a straight or L-shaped corridor of
# up to 44 m; all sixteen target classes, cycled over the seeds (each class
# five worlds, ten episodes). Placement model: adapters/sim/generate/wide.yaml,
# hand-written and not derived from the ontology.
#
# 160 episodes: 48 apartments of 3 to 9 rooms and 32 corridor floors of 5 to
# 12 rooms, two start poses each. Re-run one by hand with
# `geosem world generate --kind apartment --seed S --rooms R --target T`.
name: wide
seed: 11
max_steps: 500
min_shortest: 1.5
entries:
  - generate:
      kind: apartment
      seeds: [1, 48]
      rooms: [3, 9]
      targets: [Cup, Mug, Bottle, Apple, Banana, Orange, Book, Bowl, Plate, Pillow, Vase, Towel, RemoteControl, Keyboard, Laptop, Toaster]
    starts: 2
  - generate:
      kind: corridor
      seeds: [1, 32]
      rooms: [5, 12]
      targets: [Cup, Mug, Bottle, Apple, Banana, Orange, Book, Bowl, Plate, Pillow, Vase, Towel, RemoteControl, Keyboard, Laptop, Toaster]
    starts: 2
