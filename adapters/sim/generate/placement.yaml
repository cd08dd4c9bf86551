# The placement model of geosem-sim's world generator (adapters/sim/src/generate.rs).
#
# Written by hand for the generator, from a plain reading of how homes and
# office floors are furnished. It is deliberately NOT derived from the
# robot's knowledge base (ontology/*.ttl, rules/queries): no probability here
# was copied from, fitted to or checked against the ontology's priors, and
# the two must stay independent. A benchmark whose worlds are drawn from the
# probabilities the robot reasons with measures nothing (docs/design.md,
# "the knowledge is not the world"). Where this file and the ontology agree,
# it is because both describe ordinary buildings; where they differ (cups in
# bedrooms and bathrooms, books on counters, bottles on desks) that is on
# purpose too.
#
# Schema (every map denies unknown fields):
#   layouts.<house|office>: which zone each room gets.
#     first:    zones of the first rooms, largest room first
#     smallest: zone of the smallest room (house only), when rooms > len(first)
#     rest:     weighted draw for every other room
#   furniture.<Zone>: what stands in a room of that zone, in placement order.
#     class, p (probability the item is tried), count [min, max],
#     size [along the wall or x, depth or y] m, height m,
#     place: wall (back against a wall) | center (free standing, room to walk
#            around it) | mounted (on a wall at `elevation`, not an obstacle),
#     chairs [min, max]: chairs placed around the item (tables, desks).
#   objects: small objects and where they are put.
#     on: { SupportClass: probability that one support instance holds one }
#   targets: weighted draw of the default target class.
#
# Every class must have a colour in models/classes/sim.yaml (checked).

layouts:
  house:
    first: [LivingRoom, Kitchen, Bedroom]
    smallest: Bathroom
    rest:
      - { zone: Bedroom, weight: 3 }
      - { zone: DiningRoom, weight: 2 }
      - { zone: Office, weight: 1 }
      - { zone: Storage, weight: 1 }
      - { zone: Bathroom, weight: 1 }
  office:
    first: [Office, Pantry, VideoConferenceRoom]
    rest:
      - { zone: Office, weight: 5 }
      - { zone: Storage, weight: 1 }
      - { zone: SecurityRoom, weight: 1 }
      - { zone: Bathroom, weight: 1 }
      - { zone: VideoConferenceRoom, weight: 1 }
      - { zone: Pantry, weight: 1 }

furniture:
  LivingRoom:
    - { class: Sofa, p: 0.95, count: [1, 1], size: [2.0, 0.9], height: 0.8, place: wall }
    - { class: CoffeeTable, p: 0.8, count: [1, 1], size: [1.0, 0.6], height: 0.45, place: center }
    - { class: ShelvingUnit, p: 0.7, count: [1, 2], size: [1.2, 0.4], height: 0.5, place: wall }
    - { class: ArmChair, p: 0.6, count: [1, 2], size: [0.8, 0.8], height: 0.9, place: wall }
    - { class: SideTable, p: 0.5, count: [1, 1], size: [0.45, 0.45], height: 0.55, place: wall }
    - { class: FloorLamp, p: 0.5, count: [1, 1], size: [0.3, 0.3], height: 1.7, place: wall }
    - { class: HousePlant, p: 0.6, count: [1, 2], size: [0.4, 0.4], height: 1.0, place: wall }
    - { class: Television, p: 0.7, count: [1, 1], size: [1.2, 0.05], height: 0.7, place: mounted, elevation: 1.0 }
    - { class: Painting, p: 0.6, count: [1, 2], size: [1.0, 0.04], height: 0.6, place: mounted, elevation: 1.4 }
  Kitchen:
    - { class: CounterTop, p: 1.0, count: [1, 2], size: [2.0, 0.6], height: 0.9, place: wall }
    - { class: Fridge, p: 0.95, count: [1, 1], size: [0.7, 0.7], height: 1.8, place: wall }
    - { class: Table, p: 0.6, count: [1, 1], size: [1.0, 0.8], height: 0.75, place: center, chairs: [1, 3] }
    - { class: GarbageCan, p: 0.7, count: [1, 1], size: [0.35, 0.35], height: 0.5, place: wall }
    - { class: ShelvingUnit, p: 0.3, count: [1, 1], size: [0.8, 0.4], height: 1.2, place: wall }
  DiningRoom:
    - { class: DiningTable, p: 1.0, count: [1, 1], size: [1.6, 0.9], height: 0.75, place: center, chairs: [2, 4] }
    - { class: ShelvingUnit, p: 0.6, count: [1, 1], size: [1.4, 0.45], height: 0.9, place: wall }
    - { class: HousePlant, p: 0.5, count: [1, 1], size: [0.4, 0.4], height: 1.0, place: wall }
    - { class: Painting, p: 0.6, count: [1, 1], size: [1.0, 0.04], height: 0.6, place: mounted, elevation: 1.4 }
  Bedroom:
    - { class: Bed, p: 1.0, count: [1, 1], size: [1.6, 2.0], height: 0.5, place: wall }
    - { class: SideTable, p: 0.8, count: [1, 2], size: [0.45, 0.45], height: 0.55, place: wall }
    - { class: Dresser, p: 0.7, count: [1, 1], size: [1.2, 0.5], height: 0.9, place: wall }
    - { class: Desk, p: 0.3, count: [1, 1], size: [1.2, 0.6], height: 0.75, place: wall, chairs: [1, 1] }
    - { class: ArmChair, p: 0.2, count: [1, 1], size: [0.8, 0.8], height: 0.9, place: wall }
    - { class: Painting, p: 0.4, count: [1, 1], size: [0.8, 0.04], height: 0.6, place: mounted, elevation: 1.4 }
  Bathroom:
    - { class: Toilet, p: 1.0, count: [1, 1], size: [0.4, 0.6], height: 0.4, place: wall }
    - { class: Sink, p: 1.0, count: [1, 1], size: [0.6, 0.5], height: 0.85, place: wall }
    - { class: Bathtub, p: 0.5, count: [1, 1], size: [1.6, 0.75], height: 0.55, place: wall }
    - { class: GarbageCan, p: 0.3, count: [1, 1], size: [0.25, 0.25], height: 0.35, place: wall }
    - { class: Towel, p: 0.7, count: [1, 1], size: [0.5, 0.04], height: 0.6, place: mounted, elevation: 0.8 }
  Office:
    - { class: Desk, p: 1.0, count: [1, 3], size: [1.4, 0.7], height: 0.75, place: wall, chairs: [1, 1] }
    - { class: ShelvingUnit, p: 0.6, count: [1, 2], size: [1.0, 0.4], height: 1.6, place: wall }
    - { class: Printer, p: 0.3, count: [1, 1], size: [0.5, 0.45], height: 0.4, place: wall }
    - { class: GarbageCan, p: 0.6, count: [1, 1], size: [0.3, 0.3], height: 0.45, place: wall }
    - { class: HousePlant, p: 0.4, count: [1, 1], size: [0.4, 0.4], height: 1.1, place: wall }
    - { class: Table, p: 0.2, count: [1, 1], size: [1.0, 1.0], height: 0.75, place: center, chairs: [1, 2] }
    - { class: Whiteboard, p: 0.3, count: [1, 1], size: [1.5, 0.04], height: 1.0, place: mounted, elevation: 1.0 }
  VideoConferenceRoom:
    - { class: Table, p: 1.0, count: [1, 1], size: [2.2, 1.1], height: 0.75, place: center, chairs: [3, 6] }
    - { class: Television, p: 0.9, count: [1, 1], size: [1.4, 0.05], height: 0.8, place: mounted, elevation: 1.1 }
    - { class: Whiteboard, p: 0.6, count: [1, 1], size: [1.8, 0.04], height: 1.0, place: mounted, elevation: 1.0 }
    - { class: ShelvingUnit, p: 0.3, count: [1, 1], size: [1.0, 0.4], height: 0.9, place: wall }
  Pantry:
    - { class: CounterTop, p: 1.0, count: [1, 1], size: [2.2, 0.6], height: 0.9, place: wall }
    - { class: Fridge, p: 0.8, count: [1, 1], size: [0.7, 0.7], height: 1.8, place: wall }
    - { class: Table, p: 0.8, count: [1, 2], size: [0.9, 0.9], height: 0.75, place: center, chairs: [1, 3] }
    - { class: GarbageCan, p: 0.8, count: [1, 1], size: [0.35, 0.35], height: 0.5, place: wall }
  SecurityRoom:
    - { class: Desk, p: 1.0, count: [1, 2], size: [1.6, 0.7], height: 0.75, place: wall, chairs: [1, 1] }
    - { class: ShelvingUnit, p: 0.5, count: [1, 1], size: [1.0, 0.4], height: 1.6, place: wall }
    - { class: SecuritySign, p: 0.9, count: [1, 1], size: [0.5, 0.03], height: 0.4, place: mounted, elevation: 1.5 }
  Storage:
    - { class: ShelvingUnit, p: 1.0, count: [2, 4], size: [1.2, 0.45], height: 1.8, place: wall }
    - { class: GarbageCan, p: 0.3, count: [1, 1], size: [0.35, 0.35], height: 0.5, place: wall }
  Corridor:
    - { class: HousePlant, p: 0.5, count: [1, 2], size: [0.4, 0.4], height: 1.1, place: wall }
    - { class: GarbageCan, p: 0.4, count: [1, 1], size: [0.3, 0.3], height: 0.45, place: wall }
    - { class: Painting, p: 0.5, count: [1, 2], size: [1.0, 0.04], height: 0.6, place: mounted, elevation: 1.4 }
  Hallway:
    - { class: HousePlant, p: 0.5, count: [1, 1], size: [0.4, 0.4], height: 1.0, place: wall }
    - { class: Painting, p: 0.5, count: [1, 1], size: [1.0, 0.04], height: 0.6, place: mounted, elevation: 1.4 }

objects:
  - { class: Cup, size: [0.08, 0.08], height: 0.12, on: { CounterTop: 0.45, Table: 0.4, DiningTable: 0.45, Desk: 0.35, CoffeeTable: 0.35, SideTable: 0.25, Sink: 0.15, ShelvingUnit: 0.1 } }
  - { class: Mug, size: [0.09, 0.09], height: 0.1, on: { Desk: 0.4, CounterTop: 0.3, Table: 0.3, CoffeeTable: 0.2, SideTable: 0.2 } }
  - { class: Bottle, size: [0.07, 0.07], height: 0.25, on: { CounterTop: 0.4, Table: 0.3, DiningTable: 0.3, Desk: 0.25, Sink: 0.3, SideTable: 0.15 } }
  - { class: Bowl, size: [0.22, 0.22], height: 0.08, on: { CounterTop: 0.35, DiningTable: 0.4, Table: 0.25, CoffeeTable: 0.1 } }
  - { class: Plate, size: [0.24, 0.24], height: 0.03, on: { DiningTable: 0.5, CounterTop: 0.3, Table: 0.3 } }
  - { class: Apple, size: [0.08, 0.08], height: 0.08, on: { CounterTop: 0.3, DiningTable: 0.25, Table: 0.2, Desk: 0.1 } }
  - { class: Orange, size: [0.08, 0.08], height: 0.08, on: { CounterTop: 0.2, DiningTable: 0.2, Table: 0.15, CoffeeTable: 0.1 } }
  - { class: Banana, size: [0.18, 0.05], height: 0.05, on: { CounterTop: 0.25, Table: 0.15, DiningTable: 0.15 } }
  - { class: Book, size: [0.2, 0.28], height: 0.05, on: { ShelvingUnit: 0.6, SideTable: 0.4, Desk: 0.35, CoffeeTable: 0.35, Dresser: 0.2, CounterTop: 0.05 } }
  - { class: Laptop, size: [0.34, 0.24], height: 0.22, on: { Desk: 0.5, Table: 0.2, CoffeeTable: 0.15, Bed: 0.1, DiningTable: 0.1 } }
  - { class: Monitor, size: [0.55, 0.15], height: 0.4, on: { Desk: 0.7 } }
  - { class: Keyboard, size: [0.45, 0.15], height: 0.03, on: { Desk: 0.6 } }
  - { class: Microwave, size: [0.5, 0.35], height: 0.3, on: { CounterTop: 0.6 } }
  - { class: Toaster, size: [0.3, 0.2], height: 0.2, on: { CounterTop: 0.35 } }
  - { class: CoffeeMachine, size: [0.3, 0.3], height: 0.35, on: { CounterTop: 0.45 } }
  - { class: Vase, size: [0.15, 0.15], height: 0.3, on: { Dresser: 0.4, ShelvingUnit: 0.2, SideTable: 0.2, DiningTable: 0.15 } }
  - { class: Pillow, size: [0.4, 0.3], height: 0.15, on: { Bed: 0.9, Sofa: 0.7, ArmChair: 0.3 } }
  - { class: RemoteControl, size: [0.05, 0.16], height: 0.03, on: { CoffeeTable: 0.5, Sofa: 0.3, SideTable: 0.15 } }

targets:
  - { class: Cup, weight: 4 }
  - { class: Bottle, weight: 2 }
  - { class: Book, weight: 1 }
  - { class: Laptop, weight: 1 }
  - { class: Apple, weight: 1 }
  - { class: Mug, weight: 1 }
