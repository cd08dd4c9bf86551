# The paper's real-world case: a cup stands on a table, hidden from the
# start view by a chair in front of the table; a bottle at the table's far
# left end is visible from the start. A short hallway lies behind a door.
name: paper-cup
description: cup on a table hidden behind a chair, bottle visible on the same table
target: Cup
robot:
  start: { x: 1.0, y: 2.5, yaw: 0 }
rooms:
  - { id: lab, zone: Office, rect: [0, 0, 7, 5] }
  - { id: hall, zone: Hallway, rect: [0, 5, 7, 7] }
walls:
  - { id: outer, points: [[0, 0], [7, 0], [7, 7], [0, 7]], closed: true }
  - { id: lab-north, from: [0, 5], to: [7, 5] }
doors:
  - { id: lab-door, at: [1.5, 5], width: 1.0 }
objects:
  - { id: table-1, class: Table, at: [4.5, 2.5], size: [1.4, 0.9], height: 0.75 }
  - { id: cup-1, class: Cup, at: [4.7, 2.5], size: [0.08, 0.08], height: 0.12, on: table-1 }
  - { id: bottle-1, class: Bottle, at: [4.0, 2.9], size: [0.07, 0.07], height: 0.25, on: table-1 }
  - { id: chair-1, class: Chair, at: [3.6, 2.5], size: [0.5, 0.5], height: 1.0 }
  - { id: chair-2, class: Chair, at: [5.5, 2.5], size: [0.5, 0.5], height: 1.0 }
  - { id: shelf-1, class: ShelvingUnit, at: [6.7, 1.0], size: [0.4, 1.2], height: 1.8 }
  - { id: book-1, class: Book, at: [6.7, 1.0], size: [0.2, 0.3], height: 0.05, on: shelf-1 }
  - { id: plant-1, class: HousePlant, at: [0.5, 0.5], size: [0.4, 0.4], height: 1.0 }
  - { id: sofa-1, class: Sofa, at: [4.0, 4.45], size: [2.0, 0.9], height: 0.8 }
  - { id: bin-1, class: GarbageCan, at: [6.6, 4.6], size: [0.3, 0.3], height: 0.5 }
  - { id: lamp-1, class: FloorLamp, at: [0.4, 4.6], size: [0.3, 0.3], height: 1.7 }
  - { id: painting-1, class: Painting, at: [3.5, 0.1], size: [1.0, 0.05], height: 0.6, elevation: 1.3 }
