# A house of six rooms around a hallway. The target cup stands on the
# kitchen table; the robot starts in the main bedroom facing north.
#
#   y=10 +--------+-----+------+
#        | bedroom| bath| bed 2|
#   y=6  +---D----+--D--+--D---+
#        |        hallway      |
#   y=4.5+------D-+--------D---+
#        | living O  kitchen   |
#   y=0  +--------+------------+
#        x=0      6            10
name: house-1
description: six rooms around a hallway; the cup is on the kitchen table
target: Cup
robot:
  start: { x: 3.0, y: 7.5, yaw: 90 }
rooms:
  - { id: living, zone: LivingRoom, rect: [0, 0, 6, 4.5] }
  - { id: kitchen, zone: Kitchen, rect: [6, 0, 10, 4.5] }
  - { id: hallway, zone: Hallway, rect: [0, 4.5, 10, 6] }
  - { id: bedroom, zone: Bedroom, rect: [0, 6, 5, 10] }
  - { id: bathroom, zone: Bathroom, rect: [5, 6, 7.5, 10] }
  - { id: bedroom-2, zone: Bedroom, rect: [7.5, 6, 10, 10] }
walls:
  - { id: outer, points: [[0, 0], [10, 0], [10, 10], [0, 10]], closed: true }
  - { id: hall-south, from: [0, 4.5], to: [10, 4.5] }
  - { id: hall-north, from: [0, 6], to: [10, 6] }
  - { id: living-kitchen, from: [6, 0], to: [6, 4.5] }
  - { id: bed-bath, from: [5, 6], to: [5, 10] }
  - { id: bath-bed2, from: [7.5, 6], to: [7.5, 10] }
doors:
  - { id: door-living, at: [5.0, 4.5], width: 1.0 }
  - { id: door-kitchen, at: [8.0, 4.5], width: 1.0 }
  - { id: door-bedroom, at: [2.5, 6], width: 1.0 }
  - { id: door-bath, at: [6.25, 6], width: 1.0 }
  - { id: door-bed2, at: [8.75, 6], width: 1.0 }
openings:
  - { id: living-kitchen-opening, at: [6, 2.25], width: 1.5 }
objects:
  # living room
  - { id: sofa-1, class: Sofa, at: [3.0, 0.6], size: [2.0, 0.9], height: 0.8 }
  - { id: pillow-1, class: Pillow, at: [2.4, 0.6], size: [0.4, 0.3], height: 0.15, on: sofa-1 }
  - { id: coffee-table-1, class: CoffeeTable, at: [3.0, 2.0], size: [1.0, 0.6], height: 0.45 }
  - { id: book-1, class: Book, at: [2.8, 2.0], size: [0.2, 0.3], height: 0.05, on: coffee-table-1 }
  - { id: tv-stand, class: ShelvingUnit, at: [2.5, 4.2], size: [1.4, 0.4], height: 0.5 }
  - { id: tv-1, class: Television, at: [2.5, 4.25], size: [1.2, 0.1], height: 0.7, on: tv-stand }
  - { id: armchair-1, class: ArmChair, at: [0.6, 2.0], size: [0.8, 0.8], height: 0.9 }
  - { id: lamp-1, class: FloorLamp, at: [5.5, 0.4], size: [0.3, 0.3], height: 1.7 }
  - { id: plant-1, class: HousePlant, at: [0.4, 4.0], size: [0.4, 0.4], height: 1.0 }
  - { id: painting-1, class: Painting, at: [0.08, 2.0], size: [0.04, 1.0], height: 0.6, elevation: 1.3 }
  # kitchen
  - { id: counter-1, class: CounterTop, at: [9.6, 2.0], size: [0.6, 3.0], height: 0.9 }
  - { id: sink-1, class: Sink, at: [9.6, 1.5], size: [0.4, 0.5], height: 0.1, on: counter-1 }
  - { id: microwave-1, class: Microwave, at: [9.6, 3.0], size: [0.35, 0.5], height: 0.3, on: counter-1 }
  - { id: toaster-1, class: Toaster, at: [9.6, 0.8], size: [0.2, 0.3], height: 0.2, on: counter-1 }
  - { id: fridge-1, class: Fridge, at: [6.5, 0.45], size: [0.7, 0.7], height: 1.8 }
  - { id: table-1, class: DiningTable, at: [7.75, 2.5], size: [1.2, 0.8], height: 0.75 }
  - { id: cup-1, class: Cup, at: [7.95, 2.45], size: [0.08, 0.08], height: 0.12, on: table-1 }
  - { id: bowl-1, class: Bowl, at: [7.5, 2.6], size: [0.25, 0.25], height: 0.08, on: table-1 }
  - { id: apple-1, class: Apple, at: [7.5, 2.6], size: [0.08, 0.08], height: 0.08, on: bowl-1 }
  - { id: chair-1, class: Chair, at: [7.75, 1.7], size: [0.5, 0.5], height: 0.9 }
  - { id: chair-2, class: Chair, at: [7.75, 3.3], size: [0.5, 0.5], height: 0.9 }
  - { id: bin-1, class: GarbageCan, at: [9.6, 4.1], size: [0.3, 0.3], height: 0.5 }
  # hallway
  - { id: plant-2, class: HousePlant, at: [9.6, 5.25], size: [0.4, 0.4], height: 1.0 }
  - { id: painting-2, class: Painting, at: [4.0, 5.92], size: [1.0, 0.04], height: 0.6, elevation: 1.3 }
  # main bedroom
  - { id: bed-1, class: Bed, at: [1.1, 8.0], size: [2.0, 1.6], height: 0.5 }
  - { id: pillow-2, class: Pillow, at: [0.4, 8.0], size: [0.3, 0.5], height: 0.15, on: bed-1 }
  - { id: side-table-1, class: SideTable, at: [0.3, 9.2], size: [0.4, 0.4], height: 0.55 }
  - { id: book-2, class: Book, at: [0.3, 9.2], size: [0.2, 0.3], height: 0.05, on: side-table-1 }
  - { id: dresser-1, class: Dresser, at: [4.0, 9.65], size: [1.2, 0.5], height: 0.9 }
  - { id: vase-1, class: Vase, at: [4.2, 9.65], size: [0.15, 0.15], height: 0.3, on: dresser-1 }
  # bathroom
  - { id: toilet-1, class: Toilet, at: [5.5, 9.5], size: [0.4, 0.6], height: 0.4 }
  - { id: sink-2, class: Sink, at: [7.15, 8.5], size: [0.5, 0.6], height: 0.85 }
  - { id: bottle-1, class: Bottle, at: [7.15, 8.5], size: [0.07, 0.07], height: 0.2, on: sink-2 }
  - { id: towel-1, class: Towel, at: [6.2, 9.92], size: [0.5, 0.04], height: 0.6, elevation: 0.8 }
  # second bedroom
  - { id: bed-2, class: Bed, at: [8.75, 9.0], size: [1.0, 1.8], height: 0.5 }
  - { id: desk-2, class: Desk, at: [9.6, 7.0], size: [0.6, 1.0], height: 0.75 }
  - { id: chair-3, class: Chair, at: [9.0, 7.0], size: [0.5, 0.5], height: 0.9 }
  - { id: laptop-2, class: Laptop, at: [9.6, 7.0], size: [0.25, 0.35], height: 0.22, on: desk-2 }
