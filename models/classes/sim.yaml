# Colours of the simulator's renderer and colour-key detector (geosem-sim).
#
# Every ontology class the simulated worlds use has one RGB colour; the
# renderer paints an object's visible surfaces exactly in its class colour
# (no shading), and the colour-key detector maps these colours back to
# classes. Colours must be distinct from each other and from wall, floor and
# ceiling. Walls are drawn shaded (two tones by face orientation), so keep the
# class colours away from the wall's greys. Add a class here before using it
# in a world: a world object whose class has no colour is an error.
wall: [204, 188, 160]
floor: [112, 96, 84]
ceiling: [232, 232, 226]
classes:
  # structure
  Door: [140, 70, 20]
  Opening: [0, 150, 140]
  # furniture
  Table: [200, 120, 40]
  DiningTable: [180, 100, 20]
  CoffeeTable: [210, 150, 70]
  SideTable: [160, 110, 60]
  Desk: [150, 90, 30]
  Chair: [0, 90, 200]
  ArmChair: [40, 60, 160]
  Sofa: [120, 40, 140]
  Bed: [90, 140, 220]
  ShelvingUnit: [110, 70, 50]
  Dresser: [170, 80, 90]
  CounterTop: [80, 80, 120]
  Fridge: [150, 230, 250]
  Sink: [100, 160, 180]
  Toilet: [250, 250, 160]
  Television: [20, 20, 20]
  Whiteboard: [250, 250, 250]
  Printer: [60, 60, 60]
  GarbageCan: [40, 100, 40]
  FloorLamp: [255, 210, 120]
  HousePlant: [30, 180, 60]
  Painting: [200, 40, 160]
  SecuritySign: [255, 255, 0]
  Bathtub: [200, 230, 255]
  # devices
  Laptop: [100, 100, 140]
  Monitor: [30, 30, 90]
  Microwave: [130, 130, 100]
  Toaster: [230, 160, 110]
  CoffeeMachine: [90, 40, 20]
  # small objects
  Cup: [0, 220, 255]
  Mug: [0, 120, 255]
  Bottle: [120, 255, 120]
  Bowl: [255, 120, 200]
  Plate: [255, 240, 220]
  Apple: [220, 10, 30]
  Orange: [255, 130, 0]
  Banana: [240, 220, 0]
  Book: [150, 0, 60]
  Pillow: [255, 180, 180]
  Vase: [0, 180, 180]
  Towel: [160, 200, 120]
  RemoteControl: [70, 0, 120]
  Keyboard: [40, 40, 40]
