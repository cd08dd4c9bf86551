# An office floor like the paper's Webots scene: offices with desks, chairs,
# laptops and monitors on both sides of a corridor, a video conference room
# with a television, a restricted security room (a SecuritySign by its
# door) and a pantry whose table holds a bowl with the target orange, an
# apple and a banana. The robot starts in office A (north-west), facing
# north, away from the pantry (south-east): it must leave through office A's
# door, follow the corridor east and enter the pantry's opening.
#
#   y=12 +---------+---------+---------+---------+
#        | office A| office B| video   | security|
#        |  start  |         | conf.   |  room   |
#   y=7  +---D-----+---D-----+---D-----+---D-----+
#        |            corridor                    |
#   y=5  +---D-----+---D-----+---D---+----O------+
#        | office C| office D|office E|  pantry  |
#   y=0  +---------+---------+-------+----------+
#        x=0       5         10      14         20
name: paper-office
description: office floor after the paper's Webots scene; find the orange in the pantry
target: Orange
robot:
  start: { x: 2.5, y: 9.5, yaw: 90 }
rooms:
  - { id: office-a, zone: Office, rect: [0, 7, 5, 12] }
  - { id: office-b, zone: Office, rect: [5, 7, 10, 12] }
  - { id: video-conference, zone: VideoConferenceRoom, rect: [10, 7, 15, 12] }
  - { id: security, zone: SecurityRoom, rect: [15, 7, 20, 12] }
  - { id: corridor, zone: Corridor, rect: [0, 5, 20, 7] }
  - { id: office-c, zone: Office, rect: [0, 0, 5, 5] }
  - { id: office-d, zone: Office, rect: [5, 0, 10, 5] }
  - { id: office-e, zone: Office, rect: [10, 0, 14, 5] }
  - { id: pantry, zone: Pantry, rect: [14, 0, 20, 5] }
walls:
  - { id: outer, points: [[0, 0], [20, 0], [20, 12], [0, 12]], closed: true }
  - { id: corridor-north, from: [0, 7], to: [20, 7] }
  - { id: corridor-south, from: [0, 5], to: [20, 5] }
  - { id: north-1, from: [5, 7], to: [5, 12] }
  - { id: north-2, from: [10, 7], to: [10, 12] }
  - { id: north-3, from: [15, 7], to: [15, 12] }
  - { id: south-1, from: [5, 0], to: [5, 5] }
  - { id: south-2, from: [10, 0], to: [10, 5] }
  - { id: south-3, from: [14, 0], to: [14, 5] }
doors:
  - { id: door-a, at: [2.5, 7], width: 1.0 }
  - { id: door-b, at: [7.5, 7], width: 1.0 }
  - { id: door-vc, at: [12.5, 7], width: 1.25 }
  - { id: door-security, at: [17.5, 7], width: 1.0 }
  - { id: door-c, at: [2.5, 5], width: 1.0 }
  - { id: door-d, at: [7.5, 5], width: 1.0 }
  - { id: door-e, at: [12.0, 5], width: 1.0 }
openings:
  - { id: pantry-entrance, at: [17.0, 5], width: 1.5 }
objects:
  # office A
  - { id: desk-a, class: Desk, at: [1.5, 11.4], size: [1.4, 0.7], height: 0.75 }
  - { id: chair-a, class: Chair, at: [1.5, 10.6], size: [0.5, 0.5], height: 0.9 }
  - { id: laptop-a, class: Laptop, at: [1.2, 11.3], size: [0.35, 0.25], height: 0.22, on: desk-a }
  - { id: monitor-a, class: Monitor, at: [1.9, 11.55], size: [0.5, 0.15], height: 0.4, on: desk-a }
  - { id: shelf-a, class: ShelvingUnit, at: [4.6, 10.0], size: [0.4, 1.2], height: 1.8 }
  - { id: book-a, class: Book, at: [4.6, 10.2], size: [0.2, 0.3], height: 0.05, on: shelf-a }
  - { id: plant-a, class: HousePlant, at: [0.5, 7.5], size: [0.4, 0.4], height: 1.0 }
  - { id: bin-a, class: GarbageCan, at: [4.6, 11.6], size: [0.3, 0.3], height: 0.5 }
  # office B
  - { id: desk-b, class: Desk, at: [7.5, 11.4], size: [1.4, 0.7], height: 0.75 }
  - { id: chair-b, class: Chair, at: [7.5, 10.6], size: [0.5, 0.5], height: 0.9 }
  - { id: laptop-b, class: Laptop, at: [7.2, 11.3], size: [0.35, 0.25], height: 0.22, on: desk-b }
  - { id: monitor-b, class: Monitor, at: [7.9, 11.55], size: [0.5, 0.15], height: 0.4, on: desk-b }
  - { id: mug-b, class: Mug, at: [6.95, 11.5], size: [0.09, 0.09], height: 0.1, on: desk-b }
  - { id: printer-b, class: Printer, at: [9.6, 8.0], size: [0.5, 0.5], height: 1.0 }
  # video conference room
  - { id: table-vc, class: Table, at: [12.5, 9.8], size: [3.0, 1.2], height: 0.75 }
  - { id: chair-vc-1, class: Chair, at: [11.5, 8.8], size: [0.5, 0.5], height: 0.9 }
  - { id: chair-vc-2, class: Chair, at: [12.5, 8.8], size: [0.5, 0.5], height: 0.9 }
  - { id: chair-vc-3, class: Chair, at: [13.5, 8.8], size: [0.5, 0.5], height: 0.9 }
  - { id: chair-vc-4, class: Chair, at: [11.5, 10.8], size: [0.5, 0.5], height: 0.9 }
  - { id: chair-vc-5, class: Chair, at: [13.5, 10.8], size: [0.5, 0.5], height: 0.9 }
  - { id: laptop-vc, class: Laptop, at: [12.0, 9.8], size: [0.35, 0.25], height: 0.22, on: table-vc }
  - { id: tv-vc, class: Television, at: [12.5, 11.85], size: [1.4, 0.1], height: 0.8, elevation: 0.9 }
  - { id: whiteboard-vc, class: Whiteboard, at: [14.9, 9.5], size: [0.05, 2.0], height: 1.0, elevation: 1.0 }
  # security room (restricted)
  - { id: desk-s, class: Desk, at: [17.5, 11.4], size: [2.0, 0.7], height: 0.75 }
  - { id: chair-s, class: Chair, at: [17.5, 10.6], size: [0.5, 0.5], height: 0.9 }
  - { id: monitor-s-1, class: Monitor, at: [17.0, 11.55], size: [0.5, 0.15], height: 0.4, on: desk-s }
  - { id: monitor-s-2, class: Monitor, at: [18.0, 11.55], size: [0.5, 0.15], height: 0.4, on: desk-s }
  - { id: sign-security, class: SecuritySign, at: [16.6, 6.92], size: [0.4, 0.04], height: 0.3, elevation: 1.4 }
  # corridor
  - { id: plant-corridor, class: HousePlant, at: [19.6, 6.6], size: [0.4, 0.4], height: 1.0 }
  - { id: painting-corridor, class: Painting, at: [10.0, 6.92], size: [1.0, 0.04], height: 0.6, elevation: 1.3 }
  - { id: bin-corridor, class: GarbageCan, at: [5.5, 5.3], size: [0.3, 0.3], height: 0.5 }
  # office C
  - { id: desk-c, class: Desk, at: [1.5, 0.6], size: [1.4, 0.7], height: 0.75 }
  - { id: chair-c, class: Chair, at: [1.5, 1.4], size: [0.5, 0.5], height: 0.9 }
  - { id: laptop-c, class: Laptop, at: [1.5, 0.6], size: [0.35, 0.25], height: 0.22, on: desk-c }
  - { id: shelf-c, class: ShelvingUnit, at: [4.6, 2.5], size: [0.4, 1.2], height: 1.8 }
  # office D
  - { id: desk-d, class: Desk, at: [7.5, 0.6], size: [1.4, 0.7], height: 0.75 }
  - { id: chair-d, class: Chair, at: [7.5, 1.4], size: [0.5, 0.5], height: 0.9 }
  - { id: monitor-d, class: Monitor, at: [7.5, 0.45], size: [0.5, 0.15], height: 0.4, on: desk-d }
  - { id: plant-d, class: HousePlant, at: [9.5, 4.5], size: [0.4, 0.4], height: 1.0 }
  # office E
  - { id: desk-e, class: Desk, at: [12.0, 0.6], size: [1.4, 0.7], height: 0.75 }
  - { id: chair-e, class: Chair, at: [12.0, 1.4], size: [0.5, 0.5], height: 0.9 }
  - { id: laptop-e, class: Laptop, at: [11.7, 0.6], size: [0.35, 0.25], height: 0.22, on: desk-e }
  - { id: mug-e, class: Mug, at: [12.5, 0.6], size: [0.09, 0.09], height: 0.1, on: desk-e }
  # pantry
  - { id: counter-p, class: CounterTop, at: [17.0, 0.4], size: [4.0, 0.6], height: 0.9 }
  - { id: sink-p, class: Sink, at: [16.6, 0.4], size: [0.5, 0.4], height: 0.1, on: counter-p }
  - { id: microwave-p, class: Microwave, at: [15.4, 0.4], size: [0.5, 0.35], height: 0.3, on: counter-p }
  - { id: coffee-p, class: CoffeeMachine, at: [18.5, 0.4], size: [0.3, 0.3], height: 0.35, on: counter-p }
  - { id: fridge-p, class: Fridge, at: [19.55, 1.6], size: [0.7, 0.7], height: 1.8 }
  - { id: table-p, class: Table, at: [16.5, 3.0], size: [1.2, 0.8], height: 0.75 }
  - { id: bowl-p, class: Bowl, at: [16.5, 3.0], size: [0.25, 0.25], height: 0.08, on: table-p }
  - { id: orange-1, class: Orange, at: [16.5, 3.0], size: [0.08, 0.08], height: 0.08, on: bowl-p }
  - { id: apple-1, class: Apple, at: [16.15, 3.1], size: [0.08, 0.08], height: 0.08, on: table-p }
  - { id: banana-1, class: Banana, at: [16.85, 2.85], size: [0.2, 0.06], height: 0.05, on: table-p }
  - { id: chair-p-1, class: Chair, at: [15.5, 3.0], size: [0.5, 0.5], height: 0.9 }
  - { id: chair-p-2, class: Chair, at: [17.5, 3.0], size: [0.5, 0.5], height: 0.9 }
  - { id: bin-p, class: GarbageCan, at: [14.4, 4.6], size: [0.3, 0.3], height: 0.5 }
