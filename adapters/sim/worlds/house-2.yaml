# A house of six rooms along a corridor: living room and kitchen to the
# south, bedroom, bathroom and a home office to the north. The target apple
# lies in a bowl on the kitchen counter (a second apple is on the dining
# table); the robot starts in the office facing east.
#
#   y=9  +--------+-------+--------+
#        | bedroom| bath  | office |
#   y=6.5+---D----+---D---+---D----+
#        |         corridor        |
#   y=5  +----O---------+-----D----+
#        |  living      | kitchen  |
#   y=0  +--------------+----------+
#        x=0            7          12
name: house-2
description: six rooms along a corridor; apples in the kitchen
target: Apple
robot:
  start: { x: 9.5, y: 7.75, yaw: 0 }
rooms:
  - { id: living, zone: LivingRoom, rect: [0, 0, 7, 5] }
  - { id: kitchen, zone: Kitchen, rect: [7, 0, 12, 5] }
  - { id: corridor, zone: Corridor, rect: [0, 5, 12, 6.5] }
  - { id: bedroom, zone: Bedroom, rect: [0, 6.5, 4.5, 9] }
  - { id: bathroom, zone: Bathroom, rect: [4.5, 6.5, 7, 9] }
  - { id: office, zone: Office, rect: [7, 6.5, 12, 9] }
walls:
  - { id: outer, points: [[0, 0], [12, 0], [12, 9], [0, 9]], closed: true }
  - { id: corridor-south, from: [0, 5], to: [12, 5] }
  - { id: corridor-north, from: [0, 6.5], to: [12, 6.5] }
  - { id: living-kitchen, from: [7, 0], to: [7, 5] }
  - { id: bed-bath, from: [4.5, 6.5], to: [4.5, 9] }
  - { id: bath-office, from: [7, 6.5], to: [7, 9] }
doors:
  - { id: door-kitchen, at: [9.5, 5], width: 1.0 }
  - { id: door-bedroom, at: [2.25, 6.5], width: 1.0 }
  - { id: door-bath, at: [5.75, 6.5], width: 1.0 }
  - { id: door-office, at: [8.5, 6.5], width: 1.0 }
  - { id: door-living-kitchen, at: [7, 2.5], width: 1.0 }
openings:
  - { id: living-opening, at: [3.5, 5], width: 2.0 }
objects:
  # living room
  - { id: sofa-1, class: Sofa, at: [3.5, 0.55], size: [2.2, 0.9], height: 0.8 }
  - { id: pillow-1, class: Pillow, at: [4.2, 0.55], size: [0.4, 0.3], height: 0.15, on: sofa-1 }
  - { id: coffee-table-1, class: CoffeeTable, at: [3.5, 2.0], size: [1.2, 0.6], height: 0.45 }
  - { id: mug-1, class: Mug, at: [3.2, 2.0], size: [0.09, 0.09], height: 0.1, on: coffee-table-1 }
  - { id: remote-1, class: RemoteControl, at: [3.8, 2.1], size: [0.15, 0.05], height: 0.03, on: coffee-table-1 }
  - { id: tv-1, class: Television, at: [1.5, 4.85], size: [1.4, 0.1], height: 0.8, elevation: 0.9 }
  - { id: armchair-1, class: ArmChair, at: [0.6, 2.5], size: [0.8, 0.8], height: 0.9 }
  - { id: shelf-1, class: ShelvingUnit, at: [6.7, 4.0], size: [0.4, 1.2], height: 1.8 }
  - { id: book-1, class: Book, at: [6.7, 4.2], size: [0.2, 0.3], height: 0.05, on: shelf-1 }
  - { id: lamp-1, class: FloorLamp, at: [0.4, 0.4], size: [0.3, 0.3], height: 1.7 }
  - { id: plant-1, class: HousePlant, at: [6.5, 0.5], size: [0.4, 0.4], height: 1.0 }
  # kitchen
  - { id: counter-1, class: CounterTop, at: [9.5, 0.4], size: [4.0, 0.6], height: 0.9 }
  - { id: sink-1, class: Sink, at: [9.0, 0.4], size: [0.5, 0.4], height: 0.1, on: counter-1 }
  - { id: coffee-1, class: CoffeeMachine, at: [10.8, 0.4], size: [0.3, 0.3], height: 0.35, on: counter-1 }
  - { id: bowl-1, class: Bowl, at: [8.0, 0.4], size: [0.25, 0.25], height: 0.08, on: counter-1 }
  - { id: apple-1, class: Apple, at: [8.0, 0.4], size: [0.08, 0.08], height: 0.08, on: bowl-1 }
  - { id: banana-1, class: Banana, at: [8.4, 0.45], size: [0.2, 0.06], height: 0.05, on: counter-1 }
  - { id: fridge-1, class: Fridge, at: [11.55, 2.0], size: [0.7, 0.7], height: 1.8 }
  - { id: table-1, class: DiningTable, at: [9.5, 3.0], size: [1.4, 0.8], height: 0.75 }
  - { id: apple-2, class: Apple, at: [9.9, 3.1], size: [0.08, 0.08], height: 0.08, on: table-1 }
  - { id: plate-1, class: Plate, at: [9.2, 3.0], size: [0.25, 0.25], height: 0.02, on: table-1 }
  - { id: chair-1, class: Chair, at: [8.5, 3.0], size: [0.5, 0.5], height: 0.9 }
  - { id: chair-2, class: Chair, at: [10.5, 3.0], size: [0.5, 0.5], height: 0.9 }
  - { id: bin-1, class: GarbageCan, at: [7.4, 4.6], size: [0.3, 0.3], height: 0.5 }
  # corridor
  - { id: plant-2, class: HousePlant, at: [0.4, 5.75], size: [0.4, 0.4], height: 1.0 }
  # bedroom
  - { id: bed-1, class: Bed, at: [1.2, 7.9], size: [2.0, 1.6], height: 0.5 }
  - { id: pillow-2, class: Pillow, at: [0.4, 7.9], size: [0.3, 0.5], height: 0.15, on: bed-1 }
  - { id: dresser-1, class: Dresser, at: [3.9, 8.65], size: [1.0, 0.5], height: 0.9 }
  - { id: book-2, class: Book, at: [3.7, 8.65], size: [0.2, 0.3], height: 0.05, on: dresser-1 }
  # bathroom
  - { id: toilet-1, class: Toilet, at: [6.6, 8.5], size: [0.4, 0.6], height: 0.4 }
  - { id: sink-2, class: Sink, at: [4.9, 8.0], size: [0.5, 0.6], height: 0.85 }
  - { id: bottle-1, class: Bottle, at: [4.9, 8.0], size: [0.07, 0.07], height: 0.2, on: sink-2 }
  # office
  - { id: desk-1, class: Desk, at: [11.5, 7.75], size: [0.7, 1.4], height: 0.75 }
  - { id: chair-3, class: Chair, at: [10.8, 7.75], size: [0.5, 0.5], height: 0.9 }
  - { id: laptop-1, class: Laptop, at: [11.5, 7.5], size: [0.25, 0.35], height: 0.22, on: desk-1 }
  - { id: monitor-1, class: Monitor, at: [11.7, 8.1], size: [0.15, 0.5], height: 0.4, on: desk-1 }
  - { id: cup-1, class: Cup, at: [11.4, 8.2], size: [0.08, 0.08], height: 0.12, on: desk-1 }
  - { id: printer-1, class: Printer, at: [7.4, 8.6], size: [0.5, 0.5], height: 1.0 }
