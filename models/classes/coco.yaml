# COCO detector labels -> geosem ontology classes (ontology/core.ttl, `gs:` local names).
#
# Keys are the labels a model reports: both the VOC-style spellings of YOLOX's
# coco_classes.txt (diningtable, tvmonitor, sofa, pottedplant, motorbike, ...)
# and Ultralytics' spellings (dining table, tv, couch, potted plant, ...).
# Values are ontology classes. A label that is not listed here, or is listed
# with `~` (null), is dropped by the detector and counted as unmapped.
# Matching is exact first, then ignoring case, spaces, `_` and `-`.

person: Person

# furniture
chair: Chair
sofa: Sofa                # VOC-style
couch: Sofa               # Ultralytics
bed: Bed
diningtable: DiningTable  # VOC-style
dining table: DiningTable # Ultralytics
toilet: Toilet
pottedplant: HousePlant   # VOC-style
potted plant: HousePlant  # Ultralytics

# appliances and screens
tvmonitor: Television     # VOC-style
tv: Television            # Ultralytics
laptop: Laptop
mouse: Mouse
remote: RemoteControl
keyboard: Keyboard
cell phone: CellPhone
microwave: Microwave
oven: Oven
toaster: Toaster
sink: Sink
refrigerator: Fridge
clock: AlarmClock

# things on tables
bottle: Bottle
wine glass: WineGlass
cup: Cup
bowl: Bowl
banana: Banana
apple: Apple
orange: Orange
book: Book
vase: Vase

# COCO classes the ontology has no class for (dropped, listed so the choice is visible)
bench: ~
backpack: ~
handbag: ~
suitcase: ~
umbrella: ~
fork: ~
knife: ~
spoon: ~
sandwich: ~
broccoli: ~
carrot: ~
hot dog: ~
pizza: ~
donut: ~
cake: ~
scissors: ~
teddy bear: ~
hair drier: ~
toothbrush: ~
