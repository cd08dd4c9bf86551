# The placement model of the wide suite's kinds (apartment, corridor) in
# geosem-sim's world generator (adapters/sim/src/generate.rs).
#
# Written by hand, like placement.yaml and independently of it, to describe
# buildings unlike the default suite's: shelving units and cabinets 0.6 to
# 0.96 m high in most rooms, and the one target of a world most often on one
# of them, set back from the front edge; the rest on tables, counters,
# sinks, beds and sofas. It is NOT derived from the robot's knowledge base
# (ontology/*.ttl, rules/queries): no number here was copied from, fitted to
# or checked against the ontology's priors (docs/design.md, "the knowledge
# is not the world"). The support weights are plain judgements of where
# people keep these things in homes and offices, with a deliberate lean to
# shelves and cabinets (about two targets in three).
#
# Schema: as placement.yaml, plus
#   furniture[].heights [min, max]: a height drawn per item instead of `height`
#   single_target: the world holds exactly one instance of the target:
#     counts_as: classes that would count as the target too (never placed
#                beside it as distractors)
#     set_back_on: supports on which the target stands set back from the
#                front edge, by `setback` [min, max] metres
#
# The `on` probabilities are per support instance for distractors and the
# relative weights of the supports for the target.

layouts:
  apartment:
    first: [LivingRoom, Kitchen, Bedroom]
    smallest: Bathroom
    rest:
      - { zone: Bedroom, weight: 3 }
      - { zone: Office, weight: 1 }
      - { zone: DiningRoom, weight: 1 }
      - { zone: Storage, weight: 1 }
  corridor:
    first: [Office, Pantry, Storage]
    rest:
      - { zone: Office, weight: 5 }
      - { zone: Storage, weight: 2 }
      - { zone: VideoConferenceRoom, weight: 1 }
      - { zone: Bathroom, weight: 1 }
      - { zone: Pantry, weight: 1 }
      - { zone: SecurityRoom, weight: 0.5 }

furniture:
  LivingRoom:
    - { class: Sofa, p: 0.95, count: [1, 1], size: [2.0, 0.9], height: 0.8, place: wall }
    - { class: ShelvingUnit, p: 0.9, count: [1, 2], size: [1.2, 0.45], height: 0.9, heights: [0.6, 0.96], place: wall }
    - { class: Dresser, p: 0.5, count: [1, 1], size: [1.0, 0.5], height: 0.8, heights: [0.6, 0.96], place: wall }
    - { class: CoffeeTable, p: 0.7, count: [1, 1], size: [1.0, 0.6], height: 0.45, place: center }
    - { class: ArmChair, p: 0.5, count: [1, 1], size: [0.8, 0.8], height: 0.9, place: wall }
    - { class: HousePlant, p: 0.5, count: [1, 1], size: [0.4, 0.4], height: 1.0, place: wall }
    - { class: Television, p: 0.6, count: [1, 1], size: [1.2, 0.05], height: 0.7, place: mounted, elevation: 1.1 }
  Kitchen:
    - { class: CounterTop, p: 1.0, count: [1, 2], size: [1.8, 0.6], height: 0.9, place: wall }
    - { class: ShelvingUnit, p: 0.7, count: [1, 1], size: [1.0, 0.45], height: 0.9, heights: [0.6, 0.96], place: wall }
    - { class: Dresser, p: 0.5, count: [1, 1], size: [0.9, 0.5], height: 0.9, heights: [0.8, 0.96], place: wall }
    - { class: Fridge, p: 0.9, count: [1, 1], size: [0.7, 0.7], height: 1.8, place: wall }
    - { class: Table, p: 0.5, count: [1, 1], size: [1.0, 0.8], height: 0.75, place: center, chairs: [1, 2] }
    - { class: GarbageCan, p: 0.6, count: [1, 1], size: [0.35, 0.35], height: 0.5, place: wall }
  DiningRoom:
    - { class: DiningTable, p: 1.0, count: [1, 1], size: [1.6, 0.9], height: 0.75, place: center, chairs: [2, 4] }
    - { class: Dresser, p: 0.8, count: [1, 1], size: [1.4, 0.5], height: 0.85, heights: [0.7, 0.96], place: wall }
    - { class: ShelvingUnit, p: 0.6, count: [1, 1], size: [1.2, 0.4], height: 0.9, heights: [0.6, 0.96], place: wall }
  Bedroom:
    - { class: Bed, p: 1.0, count: [1, 1], size: [1.6, 2.0], height: 0.5, place: wall }
    - { class: Dresser, p: 0.8, count: [1, 1], size: [1.2, 0.5], height: 0.85, heights: [0.7, 0.96], place: wall }
    - { class: ShelvingUnit, p: 0.6, count: [1, 1], size: [1.0, 0.4], height: 0.8, heights: [0.6, 0.96], place: wall }
    - { class: SideTable, p: 0.6, count: [1, 2], size: [0.45, 0.45], height: 0.55, place: wall }
    - { class: Desk, p: 0.2, count: [1, 1], size: [1.2, 0.6], height: 0.75, place: wall, chairs: [1, 1] }
  Bathroom:
    - { class: Toilet, p: 1.0, count: [1, 1], size: [0.4, 0.6], height: 0.4, place: wall }
    - { class: Sink, p: 1.0, count: [1, 1], size: [0.6, 0.5], height: 0.85, place: wall }
    - { class: ShelvingUnit, p: 0.7, count: [1, 1], size: [0.8, 0.4], height: 0.9, heights: [0.6, 0.96], place: wall }
    - { class: Bathtub, p: 0.4, count: [1, 1], size: [1.6, 0.75], height: 0.55, place: wall }
  Office:
    - { class: Desk, p: 1.0, count: [1, 2], size: [1.4, 0.7], height: 0.75, place: wall, chairs: [1, 1] }
    - { class: ShelvingUnit, p: 0.9, count: [1, 2], size: [1.0, 0.45], height: 0.9, heights: [0.6, 0.96], place: wall }
    - { class: Dresser, p: 0.6, count: [1, 1], size: [0.9, 0.5], height: 0.75, heights: [0.6, 0.96], place: wall }
    - { class: GarbageCan, p: 0.5, count: [1, 1], size: [0.3, 0.3], height: 0.45, place: wall }
    - { class: HousePlant, p: 0.3, count: [1, 1], size: [0.4, 0.4], height: 1.1, place: wall }
  VideoConferenceRoom:
    - { class: Table, p: 1.0, count: [1, 1], size: [2.2, 1.1], height: 0.75, place: center, chairs: [3, 6] }
    - { class: Dresser, p: 0.7, count: [1, 1], size: [1.2, 0.5], height: 0.9, heights: [0.7, 0.96], place: wall }
    - { class: Television, p: 0.9, count: [1, 1], size: [1.4, 0.05], height: 0.8, place: mounted, elevation: 1.1 }
  Pantry:
    - { class: CounterTop, p: 1.0, count: [1, 1], size: [2.0, 0.6], height: 0.9, place: wall }
    - { class: ShelvingUnit, p: 0.8, count: [1, 2], size: [1.0, 0.45], height: 0.9, heights: [0.7, 0.96], place: wall }
    - { class: Fridge, p: 0.7, count: [1, 1], size: [0.7, 0.7], height: 1.8, place: wall }
    - { class: Table, p: 0.7, count: [1, 1], size: [0.9, 0.9], height: 0.75, place: center, chairs: [1, 3] }
  SecurityRoom:
    - { class: Desk, p: 1.0, count: [1, 1], size: [1.6, 0.7], height: 0.75, place: wall, chairs: [1, 1] }
    - { class: Dresser, p: 0.7, count: [1, 1], size: [1.0, 0.5], height: 0.9, heights: [0.7, 0.96], place: wall }
    - { class: SecuritySign, p: 0.9, count: [1, 1], size: [0.5, 0.03], height: 0.4, place: mounted, elevation: 1.5 }
  Storage:
    - { class: ShelvingUnit, p: 1.0, count: [2, 3], size: [1.2, 0.45], height: 0.9, heights: [0.6, 0.96], place: wall }
    - { class: Dresser, p: 0.5, count: [1, 1], size: [1.0, 0.5], height: 0.9, heights: [0.7, 0.96], place: wall }
  Corridor:
    - { class: Dresser, p: 0.4, count: [1, 2], size: [1.0, 0.45], height: 0.9, heights: [0.7, 0.96], place: wall }
    - { class: HousePlant, p: 0.4, count: [1, 2], size: [0.4, 0.4], height: 1.1, place: wall }
    - { class: Painting, p: 0.5, count: [1, 2], size: [1.0, 0.04], height: 0.6, place: mounted, elevation: 1.4 }

objects:
  - { class: Cup, size: [0.08, 0.08], height: 0.12, on: { ShelvingUnit: 0.3, Dresser: 0.2, CounterTop: 0.15, Table: 0.1, Desk: 0.1, Sink: 0.05 } }
  - { class: Mug, size: [0.09, 0.09], height: 0.1, on: { ShelvingUnit: 0.3, Dresser: 0.15, Desk: 0.15, CounterTop: 0.1, Table: 0.05 } }
  - { class: Bottle, size: [0.07, 0.07], height: 0.25, on: { ShelvingUnit: 0.3, Dresser: 0.15, CounterTop: 0.15, Sink: 0.1, Table: 0.05, DiningTable: 0.05 } }
  - { class: Apple, size: [0.08, 0.08], height: 0.08, on: { ShelvingUnit: 0.2, Dresser: 0.2, CounterTop: 0.15, DiningTable: 0.1, Table: 0.05 } }
  - { class: Banana, size: [0.18, 0.05], height: 0.05, on: { ShelvingUnit: 0.2, Dresser: 0.2, CounterTop: 0.15, DiningTable: 0.05, Table: 0.05 } }
  - { class: Orange, size: [0.08, 0.08], height: 0.08, on: { ShelvingUnit: 0.2, Dresser: 0.2, CounterTop: 0.15, DiningTable: 0.1, CoffeeTable: 0.05 } }
  - { class: Book, size: [0.2, 0.28], height: 0.05, on: { ShelvingUnit: 0.4, Dresser: 0.2, SideTable: 0.1, Desk: 0.1, CoffeeTable: 0.05, Bed: 0.05 } }
  - { class: Bowl, size: [0.2, 0.2], height: 0.08, on: { ShelvingUnit: 0.3, Dresser: 0.2, CounterTop: 0.15, DiningTable: 0.1, Table: 0.05 } }
  - { class: Plate, size: [0.24, 0.24], height: 0.03, on: { ShelvingUnit: 0.3, Dresser: 0.2, CounterTop: 0.1, DiningTable: 0.1, Table: 0.05 } }
  - { class: Pillow, size: [0.4, 0.3], height: 0.15, on: { ShelvingUnit: 0.25, Dresser: 0.25, Bed: 0.2, Sofa: 0.15, ArmChair: 0.05 } }
  - { class: Vase, size: [0.15, 0.15], height: 0.3, on: { ShelvingUnit: 0.3, Dresser: 0.3, SideTable: 0.1, DiningTable: 0.05, CoffeeTable: 0.05 } }
  - { class: Towel, size: [0.3, 0.25], height: 0.08, on: { ShelvingUnit: 0.3, Dresser: 0.25, Sink: 0.15, Bed: 0.05, CounterTop: 0.05 } }
  - { class: RemoteControl, size: [0.05, 0.16], height: 0.03, on: { ShelvingUnit: 0.25, Dresser: 0.25, CoffeeTable: 0.15, Sofa: 0.1, SideTable: 0.05 } }
  - { class: Keyboard, size: [0.45, 0.15], height: 0.03, on: { ShelvingUnit: 0.25, Dresser: 0.2, Desk: 0.3, Table: 0.05 } }
  - { class: Laptop, size: [0.34, 0.24], height: 0.03, on: { ShelvingUnit: 0.25, Dresser: 0.2, Desk: 0.25, Table: 0.05, CoffeeTable: 0.05, Bed: 0.05 } }
  - { class: Toaster, size: [0.3, 0.2], height: 0.2, on: { ShelvingUnit: 0.25, Dresser: 0.2, CounterTop: 0.3, Table: 0.05 } }
  - { class: Monitor, size: [0.55, 0.15], height: 0.4, on: { Desk: 0.6 } }
  - { class: Microwave, size: [0.5, 0.35], height: 0.3, on: { CounterTop: 0.5 } }
  - { class: CoffeeMachine, size: [0.3, 0.3], height: 0.35, on: { CounterTop: 0.4 } }

targets:
  - { class: Cup, weight: 1 }
  - { class: Mug, weight: 1 }
  - { class: Bottle, weight: 1 }
  - { class: Apple, weight: 1 }
  - { class: Banana, weight: 1 }
  - { class: Orange, weight: 1 }
  - { class: Book, weight: 1 }
  - { class: Bowl, weight: 1 }
  - { class: Plate, weight: 1 }
  - { class: Pillow, weight: 1 }
  - { class: Vase, weight: 1 }
  - { class: Towel, weight: 1 }
  - { class: RemoteControl, weight: 1 }
  - { class: Keyboard, weight: 1 }
  - { class: Laptop, weight: 1 }
  - { class: Toaster, weight: 1 }

single_target:
  counts_as: { Cup: [Mug] }
  set_back_on: [ShelvingUnit, Dresser]
  setback: [0.05, 0.3]
