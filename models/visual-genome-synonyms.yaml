# Visual Genome object names -> geosem ontology classes (ontology/core.ttl),
# for `geosem learn visual-genome --synonyms models/visual-genome-synonyms.yaml`.
# Keys are matched lowercased with spaces collapsed; the first of an object's
# names that is listed here wins; names not listed are ignored.
# Hand-written for geosem from common Visual Genome names.
cup: Cup
cups: Cup
coffee cup: Cup
paper cup: Cup
tea cup: Cup
teacup: Cup
mug: Mug
coffee mug: Mug
glass: WineGlass
wine glass: WineGlass
drinking glass: WineGlass
bottle: Bottle
bottles: Bottle
water bottle: Bottle
plastic bottle: Bottle
wine bottle: WineBottle
beer bottle: Bottle
soap bottle: SoapBottle
table: Table
tables: Table
dining table: DiningTable
kitchen table: DiningTable
coffee table: CoffeeTable
side table: SideTable
end table: SideTable
desk: Desk
office desk: Desk
counter: CounterTop
countertop: CounterTop
counter top: CounterTop
kitchen counter: CounterTop
chair: Chair
chairs: Chair
office chair: Chair
armchair: ArmChair
arm chair: ArmChair
stool: Stool
bar stool: Stool
sofa: Sofa
couch: Sofa
bed: Bed
shelf: ShelvingUnit
shelves: ShelvingUnit
bookshelf: ShelvingUnit
dresser: Dresser
tv stand: TVStand
fridge: Fridge
refrigerator: Fridge
sink: Sink
toilet: Toilet
bathtub: Bathtub
tub: Bathtub
washing machine: WashingMachine
whiteboard: Whiteboard
white board: Whiteboard
printer: Printer
lamp: FloorLamp
floor lamp: FloorLamp
desk lamp: DeskLamp
plant: HousePlant
potted plant: HousePlant
houseplant: HousePlant
trash can: GarbageCan
garbage can: GarbageCan
trash: GarbageCan
bin: GarbageCan
person: Person
man: Person
woman: Person
people: Person
microwave: Microwave
toaster: Toaster
coffee maker: CoffeeMachine
coffee machine: CoffeeMachine
oven: Oven
stove: Oven
tv: Television
television: Television
monitor: Monitor
computer monitor: Monitor
screen: Screen
laptop: Laptop
computer: Laptop
keyboard: Keyboard
mouse: Mouse
computer mouse: Mouse
phone: CellPhone
cell phone: CellPhone
cellphone: CellPhone
remote: RemoteControl
remote control: RemoteControl
clock: AlarmClock
alarm clock: AlarmClock
bowl: Bowl
plate: Plate
plates: Plate
dish: Plate
fruit: Fruit
apple: Apple
apples: Apple
orange: Orange
oranges: Orange
banana: Banana
bananas: Banana
book: Book
books: Book
pillow: Pillow
towel: Towel
vase: Vase
painting: Painting
picture: Painting
security sign: SecuritySign
restricted sign: SecuritySign
warning sign: SecuritySign
door: Door
doorway: Doorway
wall: Wall
floor: Floor
ceiling: Ceiling
window: Window
knife: Knife
fork: Fork
spoon: Spoon
pot: Pot
pan: Pan
kettle: Kettle
box: Box
candle: Candle
pen: Pen
pencil: Pencil
newspaper: Newspaper
statue: Statue
teddy bear: TeddyBear
tomato: Tomato
potato: Potato
bread: Bread
egg: Egg
lettuce: Lettuce
