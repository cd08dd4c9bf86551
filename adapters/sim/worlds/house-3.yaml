# A house of seven rooms on both sides of a north-south hallway. The target
# book lies on the living room's coffee table (others are on a shelf in the
# office); the robot starts in the bedroom facing east, away from it.
#
#   y=12 +--------+---+--------+
#        | kitchen|   | office |
#   y=7  |        | h +---D----+
#   y=6  +---D----+ a | bath   |
#        | living O l +---D----+ y=4.5
#        |        | l | bedroom|
#   y=0  +--------+---+--------+
#        x=0    3.5   5        9
name: house-3
description: seven rooms on both sides of a hallway; find a book
target: Book
robot:
  start: { x: 6.5, y: 2.0, yaw: 0 }
rooms:
  - { id: living, zone: LivingRoom, rect: [0, 0, 3.5, 6] }
  - { id: kitchen, zone: Kitchen, rect: [0, 6, 3.5, 12] }
  - { id: hallway, zone: Hallway, rect: [3.5, 0, 5, 12] }
  - { id: bedroom, zone: Bedroom, rect: [5, 0, 9, 4.5] }
  - { id: bathroom, zone: Bathroom, rect: [5, 4.5, 9, 7] }
  - { id: office, zone: Office, rect: [5, 7, 9, 12] }
walls:
  - { id: outer, points: [[0, 0], [9, 0], [9, 12], [0, 12]], closed: true }
  - { id: hall-west, from: [3.5, 0], to: [3.5, 12] }
  - { id: hall-east, from: [5, 0], to: [5, 12] }
  - { id: living-kitchen, from: [0, 6], to: [3.5, 6] }
  - { id: bed-bath, from: [5, 4.5], to: [9, 4.5] }
  - { id: bath-office, from: [5, 7], to: [9, 7] }
doors:
  - { id: door-bedroom, at: [5, 2.0], width: 1.0 }
  - { id: door-bath, at: [5, 5.75], width: 1.0 }
  - { id: door-office, at: [5, 9.5], width: 1.0 }
  - { id: door-kitchen, at: [3.5, 9.0], width: 1.0 }
  - { id: door-living-kitchen, at: [1.75, 6], width: 1.0 }
openings:
  - { id: living-opening, at: [3.5, 3.0], width: 1.5 }
objects:
  # living room
  - { id: sofa-1, class: Sofa, at: [0.55, 3.0], size: [0.9, 2.0], height: 0.8 }
  - { id: coffee-table-1, class: CoffeeTable, at: [1.75, 3.0], size: [0.6, 1.0], height: 0.45 }
  - { id: book-1, class: Book, at: [1.75, 2.8], size: [0.3, 0.2], height: 0.05, on: coffee-table-1 }
  - { id: vase-1, class: Vase, at: [1.75, 3.3], size: [0.15, 0.15], height: 0.3, on: coffee-table-1 }
  - { id: tv-1, class: Television, at: [3.35, 1.2], size: [0.1, 1.2], height: 0.7, elevation: 0.9 }
  - { id: armchair-1, class: ArmChair, at: [1.75, 0.6], size: [0.8, 0.8], height: 0.9 }
  - { id: lamp-1, class: FloorLamp, at: [0.4, 5.5], size: [0.3, 0.3], height: 1.7 }
  - { id: plant-1, class: HousePlant, at: [3.0, 5.5], size: [0.4, 0.4], height: 1.0 }
  # kitchen
  - { id: counter-1, class: CounterTop, at: [0.4, 9.0], size: [0.6, 4.0], height: 0.9 }
  - { id: sink-1, class: Sink, at: [0.4, 9.5], size: [0.4, 0.5], height: 0.1, on: counter-1 }
  - { id: microwave-1, class: Microwave, at: [0.4, 10.6], size: [0.35, 0.5], height: 0.3, on: counter-1 }
  - { id: coffee-1, class: CoffeeMachine, at: [0.4, 8.0], size: [0.3, 0.3], height: 0.35, on: counter-1 }
  - { id: cup-1, class: Cup, at: [0.45, 8.4], size: [0.08, 0.08], height: 0.12, on: counter-1 }
  - { id: fridge-1, class: Fridge, at: [3.0, 11.5], size: [0.7, 0.7], height: 1.8 }
  - { id: table-1, class: Table, at: [2.0, 8.5], size: [0.8, 1.2], height: 0.75 }
  - { id: bottle-1, class: Bottle, at: [2.1, 8.7], size: [0.07, 0.07], height: 0.25, on: table-1 }
  - { id: orange-1, class: Orange, at: [1.9, 8.3], size: [0.08, 0.08], height: 0.08, on: table-1 }
  - { id: chair-1, class: Chair, at: [2.0, 7.5], size: [0.5, 0.5], height: 0.9 }
  - { id: bin-1, class: GarbageCan, at: [3.1, 6.4], size: [0.3, 0.3], height: 0.5 }
  # hallway
  - { id: plant-2, class: HousePlant, at: [4.25, 11.6], size: [0.4, 0.4], height: 1.0 }
  - { id: painting-1, class: Painting, at: [4.92, 4.0], size: [0.04, 1.0], height: 0.6, elevation: 1.3 }
  # bedroom
  - { id: bed-1, class: Bed, at: [8.0, 1.1], size: [1.6, 2.0], height: 0.5 }
  - { id: pillow-1, class: Pillow, at: [8.0, 0.4], size: [0.5, 0.3], height: 0.15, on: bed-1 }
  - { id: side-table-1, class: SideTable, at: [8.7, 2.4], size: [0.4, 0.4], height: 0.55 }
  - { id: mug-1, class: Mug, at: [8.7, 2.4], size: [0.09, 0.09], height: 0.1, on: side-table-1 }
  - { id: dresser-1, class: Dresser, at: [7.0, 4.15], size: [1.2, 0.5], height: 0.9 }
  # bathroom
  - { id: toilet-1, class: Toilet, at: [8.6, 5.2], size: [0.6, 0.4], height: 0.4 }
  - { id: sink-2, class: Sink, at: [7.0, 6.6], size: [0.6, 0.5], height: 0.85 }
  - { id: bottle-2, class: Bottle, at: [7.0, 6.6], size: [0.07, 0.07], height: 0.2, on: sink-2 }
  - { id: towel-1, class: Towel, at: [8.92, 6.0], size: [0.04, 0.5], height: 0.6, elevation: 0.8 }
  # office
  - { id: desk-1, class: Desk, at: [7.5, 11.5], size: [1.4, 0.7], height: 0.75 }
  - { id: chair-2, class: Chair, at: [7.5, 10.8], size: [0.5, 0.5], height: 0.9 }
  - { id: laptop-1, class: Laptop, at: [7.3, 11.5], size: [0.35, 0.25], height: 0.22, on: desk-1 }
  - { id: monitor-1, class: Monitor, at: [7.9, 11.7], size: [0.5, 0.15], height: 0.4, on: desk-1 }
  - { id: shelf-1, class: ShelvingUnit, at: [8.6, 8.5], size: [0.4, 1.2], height: 1.8 }
  - { id: book-2, class: Book, at: [8.6, 8.3], size: [0.2, 0.3], height: 0.05, on: shelf-1 }
  - { id: book-3, class: Book, at: [8.6, 8.7], size: [0.2, 0.3], height: 0.05, on: shelf-1 }
