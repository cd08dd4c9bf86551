//! Procedural worlds: seeded houses and office floors of 3 to 10 rooms with
//! doors, furniture and small objects, for benchmarks over many buildings.
//!
//! The floor plan comes first: a house is a binary space partition of a
//! rectangle (every split line is a wall with at least one door, so every
//! room is reachable); an office floor is a corridor with rooms on both sides,
//! each with a door onto the corridor. Walls, doors and the robot's start
//! pose lie on the 0.25 m grid, so the robot's lattice (0.25 m steps from a
//! start on the grid, headings in 90 degree multiples) passes through every
//! door (doors are 1.0 m wide or more). Then the rooms get zones, furniture
//! and small objects from the placement model.
//!
//! The placement model is its own file, `adapters/sim/generate/placement.yaml`
//! (embedded), written for the generator and deliberately not derived from
//! the robot's knowledge base (`ontology/*.ttl`): evaluation worlds drawn from
//! the probabilities the robot reasons with would measure nothing.
//!
//! Every world [`Generator::generate`] returns passes [`World::validate`] and
//! has a success pose reachable from its start ([`Sim::shortest_success_path`]
//! is `Some`); a seed whose draw fails either check is redrawn from the same
//! random stream, so one seed always gives the same world.
//!
//! ```no_run
//! use geosem_sim::generate::{generate, GenerateOptions, Kind};
//! let world = generate(&GenerateOptions { kind: Kind::Office, seed: 7, rooms: Some(6), target: None })?;
//! std::fs::write("office-7.yaml", world.to_yaml()?)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::geometry::Vec2;
use crate::palette::Palette;
use crate::physics::Physics;
use crate::scene::Scene;
use crate::sim::Sim;
use crate::world::{Gap, Object, Room, StartPose, Wall, World, WorldError, Zone};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

/// The embedded placement model's source.
pub const PLACEMENT_YAML: &str = include_str!("../generate/placement.yaml");
/// Fewest rooms a generated world has.
pub const MIN_ROOMS: u32 = 3;
/// Most rooms a generated world has.
pub const MAX_ROOMS: u32 = 10;
/// Grid of walls, doors and start positions, metres.
pub const GRID: f32 = 0.25;
/// Clear width of every generated door, metres.
pub const DOOR_WIDTH: f32 = 1.0;
/// Draws per seed before giving up.
const ATTEMPTS: u32 = 40;
const WALL_THICKNESS: f32 = 0.1;

/// What kind of building to generate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum Kind {
    House,
    Office,
}

impl Kind {
    pub fn name(&self) -> &'static str {
        match self {
            Kind::House => "house",
            Kind::Office => "office",
        }
    }
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Kind {
    type Err = GenerateError;
    fn from_str(s: &str) -> Result<Kind, GenerateError> {
        match s {
            "house" => Ok(Kind::House),
            "office" => Ok(Kind::Office),
            _ => Err(GenerateError::UnknownKind(s.to_string())),
        }
    }
}

/// What to generate.
#[derive(Debug, Clone, PartialEq)]
pub struct GenerateOptions {
    pub kind: Kind,
    pub seed: u64,
    /// Rooms including corridors, 3..=10; drawn from the seed when `None`.
    pub rooms: Option<u32>,
    /// The target class; drawn from the model's `targets` when `None`.
    pub target: Option<String>,
}

impl GenerateOptions {
    pub fn new(kind: Kind, seed: u64) -> GenerateOptions {
        GenerateOptions {
            kind,
            seed,
            rooms: None,
            target: None,
        }
    }
}

/// Why a world could not be generated.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GenerateError {
    #[error("{file}:{line}:{column}: {message}")]
    ModelParse {
        file: String,
        line: u32,
        column: u32,
        message: String,
    },
    #[error("{file}: {field}: {problem}")]
    ModelInvalid {
        file: String,
        field: String,
        problem: String,
    },
    #[error("unknown world kind {0:?} (known: house, office)")]
    UnknownKind(String),
    #[error("rooms: {0} is out of range ({MIN_ROOMS}..={MAX_ROOMS})")]
    RoomsOutOfRange(u32),
    #[error("target {class:?} is not a small object of the placement model (known: {})", known.join(", "))]
    UnknownTarget { class: String, known: Vec<String> },
    #[error("no valid, solvable {kind} with {rooms} rooms for seed {seed} after {attempts} draws")]
    Exhausted {
        kind: Kind,
        seed: u64,
        rooms: u32,
        attempts: u32,
    },
    #[error(transparent)]
    World(#[from] WorldError),
}

// ------------------------------------------------------------------ the model

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlacementModel {
    layouts: Layouts,
    furniture: BTreeMap<String, Vec<Furniture>>,
    objects: Vec<SmallObject>,
    targets: Vec<TargetWeight>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Layouts {
    house: ZoneMix,
    office: ZoneMix,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ZoneMix {
    first: Vec<Zone>,
    #[serde(default)]
    smallest: Option<Zone>,
    rest: Vec<ZoneWeight>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ZoneWeight {
    zone: Zone,
    weight: f32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
enum Place {
    Wall,
    Center,
    Mounted,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Furniture {
    class: String,
    p: f32,
    count: [u32; 2],
    size: [f32; 2],
    height: f32,
    place: Place,
    #[serde(default)]
    elevation: Option<f32>,
    #[serde(default)]
    chairs: Option<[u32; 2]>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SmallObject {
    class: String,
    size: [f32; 2],
    height: f32,
    on: BTreeMap<String, f32>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct TargetWeight {
    class: String,
    weight: f32,
}

/// The generator: a placement model checked against a palette.
#[derive(Debug, Clone)]
pub struct Generator {
    model: PlacementModel,
    file: String,
}

/// [`Generator::generate`] with the embedded placement model.
pub fn generate(options: &GenerateOptions) -> Result<World, GenerateError> {
    Generator::embedded()?.generate(options)
}

impl Generator {
    /// The embedded `adapters/sim/generate/placement.yaml`.
    pub fn embedded() -> Result<Generator, GenerateError> {
        Generator::from_yaml_str(PLACEMENT_YAML, "adapters/sim/generate/placement.yaml")
    }

    /// Parses and checks a placement model (`file` labels messages): every
    /// class needs a colour in the default palette, numbers must make sense.
    pub fn from_yaml_str(src: &str, file: &str) -> Result<Generator, GenerateError> {
        let model: PlacementModel = serde_saphyr::from_str(src).map_err(|e| {
            let (line, column, message) = crate::world::yaml_error_parts(&e);
            GenerateError::ModelParse {
                file: file.to_string(),
                line,
                column,
                message,
            }
        })?;
        let g = Generator {
            model,
            file: file.to_string(),
        };
        g.check(&Palette::default())?;
        Ok(g)
    }

    fn invalid(&self, field: String, problem: impl Into<String>) -> GenerateError {
        GenerateError::ModelInvalid {
            file: self.file.clone(),
            field,
            problem: problem.into(),
        }
    }

    fn check(&self, palette: &Palette) -> Result<(), GenerateError> {
        let coloured = |c: &str| palette.class_index(c).is_some();
        for (zone, items) in &self.model.furniture {
            if !Zone::ALL.iter().any(|z| z.name() == zone) {
                return Err(self.invalid(format!("furniture.{zone}"), "not a zone"));
            }
            for (i, f) in items.iter().enumerate() {
                let field = |s: &str| format!("furniture.{zone}[{i}] ({}).{s}", f.class);
                if !coloured(&f.class) {
                    return Err(self.invalid(field("class"), "no colour in the palette"));
                }
                if !(0.0..=1.0).contains(&f.p) {
                    return Err(self.invalid(field("p"), "must be in 0..1"));
                }
                if f.count[0] > f.count[1] || f.count[1] > 10 {
                    return Err(self.invalid(field("count"), "needs min <= max <= 10"));
                }
                if !(f.size.iter().all(|s| *s > 0.0 && *s < 5.0) && f.height > 0.0) {
                    return Err(self.invalid(field("size"), "sizes must be in 0..5 m"));
                }
                if f.place == Place::Mounted && f.elevation.is_none() {
                    return Err(self.invalid(field("elevation"), "a mounted item needs one"));
                }
            }
        }
        for (i, o) in self.model.objects.iter().enumerate() {
            let field = |s: &str| format!("objects[{i}] ({}).{s}", o.class);
            if !coloured(&o.class) {
                return Err(self.invalid(field("class"), "no colour in the palette"));
            }
            for (s, p) in &o.on {
                if !coloured(s) {
                    return Err(self.invalid(field("on"), format!("{s}: no colour")));
                }
                if !(0.0..=1.0).contains(p) {
                    return Err(self.invalid(field("on"), format!("{s}: must be in 0..1")));
                }
            }
        }
        for (i, t) in self.model.targets.iter().enumerate() {
            if !self.model.objects.iter().any(|o| o.class == t.class) {
                return Err(self.invalid(
                    format!("targets[{i}] ({})", t.class),
                    "not one of `objects`",
                ));
            }
        }
        if self.model.targets.is_empty() {
            return Err(self.invalid("targets".into(), "needs at least one class"));
        }
        Ok(())
    }

    /// The classes that can be targets (the model's small objects).
    pub fn target_classes(&self) -> Vec<String> {
        self.model.objects.iter().map(|o| o.class.clone()).collect()
    }

    /// One world for the options. Deterministic per options.
    pub fn generate(&self, options: &GenerateOptions) -> Result<World, GenerateError> {
        let kind_tag = match options.kind {
            Kind::House => 0x0068_6f75_7365_u64,
            Kind::Office => 0x6f66_6669_6365_u64,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(options.seed ^ kind_tag.rotate_left(17));
        let rooms = match options.rooms {
            Some(r) if (MIN_ROOMS..=MAX_ROOMS).contains(&r) => r,
            Some(r) => return Err(GenerateError::RoomsOutOfRange(r)),
            None => rng.random_range(MIN_ROOMS..=MAX_ROOMS),
        };
        let target = match &options.target {
            Some(t) => {
                if !self.model.objects.iter().any(|o| &o.class == t) {
                    return Err(GenerateError::UnknownTarget {
                        class: t.clone(),
                        known: self.target_classes(),
                    });
                }
                t.clone()
            }
            None => {
                let w: Vec<f32> = self.model.targets.iter().map(|t| t.weight).collect();
                self.model.targets[weighted(&mut rng, &w)].class.clone()
            }
        };
        let name = match options.rooms {
            Some(_) => format!("{}-s{}-r{rooms}", options.kind, options.seed),
            None => format!("{}-s{}", options.kind, options.seed),
        };
        for _ in 0..ATTEMPTS {
            let plan = match options.kind {
                Kind::House => house_plan(&mut rng, rooms as usize),
                Kind::Office => office_plan(&mut rng, rooms as usize),
            };
            let Some(plan) = plan else { continue };
            if let Some(world) = self.furnish(&mut rng, &plan, options, &name, &target)? {
                return Ok(world);
            }
        }
        Err(GenerateError::Exhausted {
            kind: options.kind,
            seed: options.seed,
            rooms,
            attempts: ATTEMPTS,
        })
    }

    /// Zones, furniture, objects, start; `None` when this draw fails.
    fn furnish(
        &self,
        rng: &mut ChaCha8Rng,
        plan: &Plan,
        options: &GenerateOptions,
        name: &str,
        target: &str,
    ) -> Result<Option<World>, GenerateError> {
        let zones = self.assign_zones(rng, plan, options.kind);
        let first = plan.rooms[0];
        let mut world = World::new(
            name,
            target,
            StartPose {
                x: first.x0 + 0.5,
                y: first.y0 + 0.5,
                yaw: 0.0,
            },
        );
        world.description = Some(format!(
            "generated {} (seed {}, {} rooms) by geosem-sim's generator; placement model: adapters/sim/generate/placement.yaml",
            options.kind,
            options.seed,
            plan.rooms.len()
        ));
        world.walls.push(Wall {
            id: "outer".into(),
            from: None,
            to: None,
            points: Some(vec![
                [plan.outer.x0, plan.outer.y0],
                [plan.outer.x1, plan.outer.y0],
                [plan.outer.x1, plan.outer.y1],
                [plan.outer.x0, plan.outer.y1],
            ]),
            closed: true,
            thickness: WALL_THICKNESS,
        });
        for (i, (a, b)) in plan.walls.iter().enumerate() {
            world.walls.push(Wall {
                id: format!("wall-{i}"),
                from: Some(*a),
                to: Some(*b),
                points: None,
                closed: false,
                thickness: WALL_THICKNESS,
            });
        }
        for (i, d) in plan.doors.iter().enumerate() {
            world.doors.push(Gap {
                id: format!("door-{i}"),
                at: d.at,
                width: DOOR_WIDTH,
                height: None,
            });
        }
        let mut layout = Layout::new(plan);
        for (i, (r, z)) in plan.rooms.iter().zip(&zones).enumerate() {
            world.rooms.push(Room {
                id: format!("room-{i}-{}", z.name().to_lowercase()),
                zone: *z,
                rect: Some([r.x0, r.y0, r.x1, r.y1]),
                polygon: None,
            });
            if let Some(items) = self.model.furniture.get(z.name()) {
                for f in items {
                    layout.furnish_room(rng, i, f);
                }
            }
        }
        let mut objects = layout.objects;
        self.place_small_objects(rng, &mut objects, target);
        if !objects.iter().any(|o| o.class == target)
            && !self.force_target(rng, &mut objects, target)
        {
            return Ok(None);
        }
        let mut counts: BTreeMap<String, u32> = BTreeMap::new();
        let ids: Vec<String> = objects
            .iter()
            .map(|o| {
                let n = counts.entry(o.class.clone()).or_insert(0);
                *n += 1;
                format!("{}-{}", o.class.to_lowercase(), n)
            })
            .collect();
        world.objects = objects
            .iter()
            .zip(&ids)
            .map(|(o, id)| Object {
                id: id.clone(),
                class: o.class.clone(),
                at: [o.rect.cx(), o.rect.cy()],
                size: [o.rect.w(), o.rect.h()],
                height: o.height,
                yaw: 0.0,
                on: o.on.map(|j| ids[j].clone()),
                elevation: o.elevation,
            })
            .collect();
        // The structure only: the start is not drawn yet (and the draws
        // of every seed stay what they were).
        if world.validate_structure().is_err() {
            return Ok(None);
        }
        match sample_start(&world, target, rng, 2.0, 60) {
            Some((start, _)) => {
                world.robot.start = start;
                world.validate()?;
                Ok(Some(world))
            }
            None => Ok(None),
        }
    }

    fn assign_zones(&self, rng: &mut ChaCha8Rng, plan: &Plan, kind: Kind) -> Vec<Zone> {
        let mix = match kind {
            Kind::House => &self.model.layouts.house,
            Kind::Office => &self.model.layouts.office,
        };
        let mut zones = vec![None; plan.rooms.len()];
        if let Some(c) = plan.corridor {
            zones[c] = Some(Zone::Corridor);
        }
        let mut order: Vec<usize> = (0..plan.rooms.len())
            .filter(|&i| zones[i].is_none())
            .collect();
        order.sort_by(|&a, &b| {
            plan.rooms[b]
                .area()
                .total_cmp(&plan.rooms[a].area())
                .then(a.cmp(&b))
        });
        if let (Some(z), true) = (mix.smallest, order.len() > mix.first.len()) {
            if let Some(&last) = order.last() {
                zones[last] = Some(z);
                order.pop();
            }
        }
        let weights: Vec<f32> = mix.rest.iter().map(|z| z.weight).collect();
        for (k, &i) in order.iter().enumerate() {
            let z = match mix.first.get(k) {
                Some(z) => *z,
                None if !weights.is_empty() => mix.rest[weighted(rng, &weights)].zone,
                None => Zone::Storage,
            };
            zones[i] = Some(z);
        }
        zones
            .into_iter()
            .map(|z| z.unwrap_or(Zone::Storage))
            .collect()
    }
}

impl Generator {
    /// Small objects on the supports the model allows, each with the
    /// model's probability per support instance.
    fn place_small_objects(&self, rng: &mut ChaCha8Rng, objects: &mut Vec<Placed>, target: &str) {
        let supports = objects.len();
        for s in 0..supports {
            if objects[s].elevation.is_some() || objects[s].on.is_some() {
                continue;
            }
            let mut here: Vec<Rect> = Vec::new();
            for def in &self.model.objects {
                let Some(&p) = def.on.get(&objects[s].class) else {
                    continue;
                };
                if here.len() >= 4 || rng.random::<f32>() >= p {
                    continue;
                }
                if let Some(r) = place_on(rng, &objects[s].rect, def.size, &here) {
                    here.push(r);
                    objects.push(Placed::small(def, r, s));
                }
            }
        }
        let _ = target;
    }

    /// One target instance on a support the model allows for it.
    fn force_target(&self, rng: &mut ChaCha8Rng, objects: &mut Vec<Placed>, target: &str) -> bool {
        let Some(def) = self.model.objects.iter().find(|o| o.class == target) else {
            return false;
        };
        let candidates: Vec<(usize, f32)> = objects
            .iter()
            .enumerate()
            .filter(|(_, o)| o.elevation.is_none() && o.on.is_none())
            .filter_map(|(i, o)| def.on.get(&o.class).map(|p| (i, *p)))
            .filter(|(_, p)| *p > 0.0)
            .collect();
        if candidates.is_empty() {
            return false;
        }
        let w: Vec<f32> = candidates.iter().map(|c| c.1).collect();
        let s = candidates[weighted(rng, &w)].0;
        let here: Vec<Rect> = objects
            .iter()
            .filter(|o| o.on == Some(s))
            .map(|o| o.rect)
            .collect();
        match place_on(rng, &objects[s].rect, def.size, &here) {
            Some(r) => {
                objects.push(Placed::small(def, r, s));
                true
            }
            None => false,
        }
    }
}

/// A start pose for an episode: a free point of the 0.25 m grid inside a
/// room (rooms without an instance of the target first), a yaw of 0, 90,
/// 180 or 270 degrees, from which a success pose is reachable on the
/// robot's lattice at least `min_shortest` metres away. Returns the pose and
/// that shortest path; `None` after `attempts` candidates.
pub fn sample_start(
    world: &World,
    target: &str,
    rng: &mut impl Rng,
    min_shortest: f32,
    attempts: u32,
) -> Option<(StartPose, f64)> {
    if world.rooms.is_empty() {
        return None;
    }
    let scene = Scene::build(world);
    let physics = Physics::new(&scene, world.robot.radius);
    let with_target: Vec<bool> = world
        .rooms
        .iter()
        .map(|r| {
            world.instances_of(target).any(|i| {
                let a = world.objects[i].at;
                r.contains(Vec2::new(a[0], a[1]))
            })
        })
        .collect();
    let others: Vec<usize> = (0..world.rooms.len())
        .filter(|&i| !with_target[i])
        .collect();
    for k in 0..attempts {
        // Mostly from rooms without the target, so episodes cross doors.
        let room = if !others.is_empty() && (k % 4 != 3) {
            others[rng.random_range(0..others.len())]
        } else {
            rng.random_range(0..world.rooms.len())
        };
        let outline = world.rooms[room].outline();
        let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
        for p in &outline {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let i0 = ((lo.x + 0.3) / GRID).ceil() as i32;
        let i1 = ((hi.x - 0.3) / GRID).floor() as i32;
        let j0 = ((lo.y + 0.3) / GRID).ceil() as i32;
        let j1 = ((hi.y - 0.3) / GRID).floor() as i32;
        if i0 > i1 || j0 > j1 {
            continue;
        }
        let p = Vec2::new(
            rng.random_range(i0..=i1) as f32 * GRID,
            rng.random_range(j0..=j1) as f32 * GRID,
        );
        let yaw = 90.0 * rng.random_range(0..4) as f32;
        if !world.rooms[room].contains(p) || physics.collision_at(p).is_some() {
            continue;
        }
        let mut w = world.clone();
        w.robot.start = StartPose {
            x: p.x,
            y: p.y,
            yaw,
        };
        let Ok(sim) = Sim::new(&w, 0) else { continue };
        match sim.shortest_success_path(target) {
            Some(d) if d >= min_shortest as f64 => return Some((w.robot.start, d)),
            _ => continue,
        }
    }
    None
}

// ------------------------------------------------------------ floor plans

#[derive(Debug, Clone, Copy, PartialEq)]
struct Rect {
    x0: f32,
    y0: f32,
    x1: f32,
    y1: f32,
}

impl Rect {
    fn new(x0: f32, y0: f32, x1: f32, y1: f32) -> Rect {
        Rect { x0, y0, x1, y1 }
    }
    fn w(&self) -> f32 {
        self.x1 - self.x0
    }
    fn h(&self) -> f32 {
        self.y1 - self.y0
    }
    fn cx(&self) -> f32 {
        (self.x0 + self.x1) * 0.5
    }
    fn cy(&self) -> f32 {
        (self.y0 + self.y1) * 0.5
    }
    fn area(&self) -> f32 {
        self.w() * self.h()
    }
    fn inset(&self, m: f32) -> Rect {
        Rect::new(self.x0 + m, self.y0 + m, self.x1 - m, self.y1 - m)
    }
    /// Separation along the better axis: positive when apart, <= 0 when
    /// the rectangles touch or overlap.
    fn gap(&self, o: &Rect) -> f32 {
        (o.x0 - self.x1)
            .max(self.x0 - o.x1)
            .max(o.y0 - self.y1)
            .max(self.y0 - o.y1)
    }
    fn centred(cx: f32, cy: f32, w: f32, h: f32) -> Rect {
        Rect::new(cx - w * 0.5, cy - h * 0.5, cx + w * 0.5, cy + h * 0.5)
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Door {
    at: [f32; 2],
    /// The wall runs along x (a door between rooms south and north of it).
    along_x: bool,
}

/// Rooms, interior walls and doors of a floor.
#[derive(Debug, Clone)]
struct Plan {
    outer: Rect,
    rooms: Vec<Rect>,
    walls: Vec<([f32; 2], [f32; 2])>,
    doors: Vec<Door>,
    corridor: Option<usize>,
}

fn snap(v: f32, g: f32) -> f32 {
    (v / g).round() * g
}

/// A random point of the grid `g` in `[lo, hi]`, or `None` when there is none.
fn grid_in(rng: &mut impl Rng, lo: f32, hi: f32, g: f32) -> Option<f32> {
    let a = (lo / g - 1e-4).ceil() as i64;
    let b = (hi / g + 1e-4).floor() as i64;
    (a <= b).then(|| rng.random_range(a..=b) as f32 * g)
}

const MIN_SIDE: f32 = 2.5;
/// Door centres keep this far from the ends of their shared wall.
const DOOR_MARGIN: f32 = 0.75;

/// A house: binary space partition; each split line is a wall with a door.
fn house_plan(rng: &mut impl Rng, k: usize) -> Option<Plan> {
    let area = k as f32 * rng.random_range(11.0..17.0);
    let aspect: f32 = rng.random_range(1.0..1.5);
    let w = snap((area * aspect).sqrt(), 0.5).max(2.0 * MIN_SIDE);
    let h = snap(area / w, 0.5).max(MIN_SIDE + 1.5);
    let outer = Rect::new(0.0, 0.0, w, h);
    let mut rooms = vec![outer];
    // (vertical, at, lo, hi): a split line x = at (vertical) or y = at.
    let mut splits: Vec<(bool, f32, f32, f32)> = Vec::new();
    while rooms.len() < k {
        let mut order: Vec<usize> = (0..rooms.len()).collect();
        order.sort_by(|&a, &b| rooms[b].area().total_cmp(&rooms[a].area()).then(a.cmp(&b)));
        let mut split = None;
        'rooms: for &i in &order {
            let r = rooms[i];
            let longer_x = r.w() >= r.h();
            for vertical in [longer_x, !longer_x] {
                let (lo, hi) = if vertical { (r.x0, r.x1) } else { (r.y0, r.y1) };
                if let Some(t) = grid_in(rng, lo + MIN_SIDE, hi - MIN_SIDE, 0.5) {
                    split = Some((i, vertical, t));
                    break 'rooms;
                }
            }
        }
        let (i, vertical, t) = split?;
        let r = rooms[i];
        if vertical {
            rooms[i] = Rect { x1: t, ..r };
            rooms.push(Rect { x0: t, ..r });
            splits.push((true, t, r.y0, r.y1));
        } else {
            rooms[i] = Rect { y1: t, ..r };
            rooms.push(Rect { y0: t, ..r });
            splits.push((false, t, r.x0, r.x1));
        }
    }
    let mut doors = Vec::new();
    let mut walls = Vec::new();
    for &(vertical, t, lo, hi) in &splits {
        walls.push(if vertical {
            ([t, lo], [t, hi])
        } else {
            ([lo, t], [hi, t])
        });
        // Pairs of rooms facing each other across this line, and their overlap.
        let mut pairs: Vec<(f32, f32)> = Vec::new();
        for a in &rooms {
            for b in &rooms {
                let (touch, a_lo, a_hi, b_lo, b_hi) = if vertical {
                    (
                        (a.x1 - t).abs() < 1e-3 && (b.x0 - t).abs() < 1e-3,
                        a.y0,
                        a.y1,
                        b.y0,
                        b.y1,
                    )
                } else {
                    (
                        (a.y1 - t).abs() < 1e-3 && (b.y0 - t).abs() < 1e-3,
                        a.x0,
                        a.x1,
                        b.x0,
                        b.x1,
                    )
                };
                if !touch {
                    continue;
                }
                let (o0, o1) = (a_lo.max(b_lo).max(lo), a_hi.min(b_hi).min(hi));
                if o1 - o0 >= DOOR_WIDTH + 2.0 * DOOR_MARGIN - 0.5 + 1e-3 {
                    pairs.push((o0, o1));
                }
            }
        }
        if pairs.is_empty() {
            return None;
        }
        pairs.shuffle(rng);
        let n = if pairs.len() > 1 && rng.random::<f32>() < 0.25 {
            2
        } else {
            1
        };
        for &(o0, o1) in pairs.iter().take(n) {
            let c = grid_in(rng, o0 + DOOR_MARGIN, o1 - DOOR_MARGIN, GRID)?;
            doors.push(Door {
                at: if vertical { [t, c] } else { [c, t] },
                along_x: !vertical,
            });
        }
    }
    Some(Plan {
        outer,
        rooms,
        walls,
        doors,
        corridor: None,
    })
}

/// An office floor: a corridor along x with rooms south and north of it.
fn office_plan(rng: &mut impl Rng, k: usize) -> Option<Plan> {
    let n = k.saturating_sub(1).max(2);
    let ns = n.div_ceil(2);
    let nn = n - ns;
    let ds = snap(rng.random_range(3.5..5.0), 0.5);
    let dn = snap(rng.random_range(3.5..5.0), 0.5);
    let c = snap(rng.random_range(1.5..2.5), 0.5);
    let mut xs = vec![0.0f32];
    for _ in 0..ns {
        let last = *xs.last()?;
        xs.push(last + snap(rng.random_range(3.0..5.0), 0.5));
    }
    let w = *xs.last()?;
    let mut xn = vec![0.0f32];
    for j in 1..nn {
        let ideal = w * j as f32 / nn as f32;
        xn.push(snap(ideal + rng.random_range(-0.6..0.6), 0.5));
    }
    xn.push(w);
    if xn.windows(2).any(|p| p[1] - p[0] < MIN_SIDE) {
        return None;
    }
    let (yc0, yc1) = (ds, ds + c);
    let h = yc1 + dn;
    let mut rooms = Vec::new();
    let mut walls = vec![([0.0, yc0], [w, yc0]), ([0.0, yc1], [w, yc1])];
    let mut doors = Vec::new();
    for p in xs.windows(2) {
        rooms.push(Rect::new(p[0], 0.0, p[1], yc0));
        let x = grid_in(rng, p[0] + DOOR_MARGIN, p[1] - DOOR_MARGIN, GRID)?;
        doors.push(Door {
            at: [x, yc0],
            along_x: true,
        });
    }
    let corridor = rooms.len();
    rooms.push(Rect::new(0.0, yc0, w, yc1));
    for p in xn.windows(2) {
        rooms.push(Rect::new(p[0], yc1, p[1], h));
        let x = grid_in(rng, p[0] + DOOR_MARGIN, p[1] - DOOR_MARGIN, GRID)?;
        doors.push(Door {
            at: [x, yc1],
            along_x: true,
        });
    }
    for (xsplit, y0, y1) in xs[1..xs.len() - 1]
        .iter()
        .map(|x| (*x, 0.0, yc0))
        .chain(xn[1..xn.len() - 1].iter().map(|x| (*x, yc1, h)))
    {
        walls.push(([xsplit, y0], [xsplit, y1]));
        // Now and then a door between neighbouring rooms.
        if rng.random::<f32>() < 0.25 {
            if let Some(y) = grid_in(rng, y0 + DOOR_MARGIN, y1 - DOOR_MARGIN, GRID) {
                doors.push(Door {
                    at: [xsplit, y],
                    along_x: false,
                });
            }
        }
    }
    Some(Plan {
        outer: Rect::new(0.0, 0.0, w, h),
        rooms,
        walls,
        doors,
        corridor: Some(corridor),
    })
}

// ---------------------------------------------------------------- furniture

/// An object being placed (axis-aligned footprint).
#[derive(Debug, Clone)]
struct Placed {
    class: String,
    rect: Rect,
    height: f32,
    elevation: Option<f32>,
    /// Index of the support.
    on: Option<usize>,
    /// Free space it wants to every other floor object.
    clearance: f32,
}

impl Placed {
    fn small(def: &SmallObject, rect: Rect, support: usize) -> Placed {
        Placed {
            class: def.class.clone(),
            rect,
            height: def.height,
            elevation: None,
            on: Some(support),
            clearance: 0.0,
        }
    }
    fn is_floor(&self) -> bool {
        self.on.is_none() && self.elevation.is_none()
    }
}

/// A small object's footprint on a support, apart from the others there.
fn place_on(rng: &mut impl Rng, support: &Rect, size: [f32; 2], others: &[Rect]) -> Option<Rect> {
    for _ in 0..8 {
        let (w, h) = if rng.random::<bool>() {
            (size[0], size[1])
        } else {
            (size[1], size[0])
        };
        let m = 0.03;
        let (x0, x1) = (support.x0 + w * 0.5 + m, support.x1 - w * 0.5 - m);
        let (y0, y1) = (support.y0 + h * 0.5 + m, support.y1 - h * 0.5 - m);
        if x0 > x1 || y0 > y1 {
            continue;
        }
        let r = Rect::centred(
            snap(rng.random_range(x0..=x1), 0.01),
            snap(rng.random_range(y0..=y1), 0.01),
            w,
            h,
        );
        if others.iter().all(|o| r.gap(o) > 0.02) {
            return Some(r);
        }
    }
    None
}

/// Furniture placement state over a plan.
struct Layout<'a> {
    plan: &'a Plan,
    objects: Vec<Placed>,
    /// Areas in front of doors that stay free.
    keepout: Vec<Rect>,
    covered: Vec<f32>,
}

/// Which wall of a room an item stands against: 0 south, 1 north, 2 west, 3 east.
type Side = u8;

const CHAIR: [f32; 2] = [0.45, 0.45];
const CHAIR_HEIGHT: f32 = 0.9;
/// Clear space around free-standing furniture: the robot (0.42 m) must
/// pass on its 0.25 m lattice.
const WALKWAY: f32 = 0.8;

impl<'a> Layout<'a> {
    fn new(plan: &'a Plan) -> Layout<'a> {
        let keepout = plan
            .doors
            .iter()
            .map(|d| {
                let (along, across) = (DOOR_WIDTH * 0.5 + 0.45, 1.1);
                if d.along_x {
                    Rect::centred(d.at[0], d.at[1], 2.0 * along, 2.0 * across)
                } else {
                    Rect::centred(d.at[0], d.at[1], 2.0 * across, 2.0 * along)
                }
            })
            .collect();
        Layout {
            plan,
            objects: Vec::new(),
            keepout,
            covered: vec![0.0; plan.rooms.len()],
        }
    }

    fn interior(&self, room: usize) -> Rect {
        self.plan.rooms[room].inset(WALL_THICKNESS * 0.5 + 0.02)
    }

    fn fits(&self, room: usize, r: &Rect, clearance: f32, parent: Option<usize>) -> bool {
        let inner = self.interior(room);
        if r.x0 < inner.x0 - 1e-4
            || r.y0 < inner.y0 - 1e-4
            || r.x1 > inner.x1 + 1e-4
            || r.y1 > inner.y1 + 1e-4
        {
            return false;
        }
        if self.keepout.iter().any(|k| r.gap(k) <= 0.0) {
            return false;
        }
        if self.covered[room] + r.area() > 0.35 * self.plan.rooms[room].area() {
            return false;
        }
        self.objects
            .iter()
            .enumerate()
            .filter(|(_, o)| o.is_floor())
            .all(|(i, o)| {
                let need = if Some(i) == parent {
                    0.02
                } else {
                    clearance.max(o.clearance)
                };
                r.gap(&o.rect) >= need
            })
    }

    /// Tries to place one furniture item (and its chairs) in a room.
    fn furnish_room(&mut self, rng: &mut ChaCha8Rng, room: usize, f: &Furniture) {
        if rng.random::<f32>() >= f.p {
            return;
        }
        let n = rng.random_range(f.count[0]..=f.count[1]);
        for _ in 0..n {
            for _ in 0..25 {
                let Some((rect, side)) = self.propose(rng, room, f) else {
                    continue;
                };
                if f.place == Place::Mounted {
                    let clear = self.keepout.iter().all(|k| rect.gap(k) > 0.0)
                        && self
                            .objects
                            .iter()
                            .filter(|o| o.elevation.is_some())
                            .all(|o| rect.gap(&o.rect) > 0.1);
                    if clear {
                        self.objects.push(Placed {
                            class: f.class.clone(),
                            rect,
                            height: f.height,
                            elevation: f.elevation,
                            on: None,
                            clearance: 0.0,
                        });
                        break;
                    }
                    continue;
                }
                let clearance = if f.place == Place::Center {
                    WALKWAY
                } else {
                    0.05
                };
                if !self.fits(room, &rect, clearance, None) {
                    continue;
                }
                self.covered[room] += rect.area();
                self.objects.push(Placed {
                    class: f.class.clone(),
                    rect,
                    height: f.height,
                    elevation: None,
                    on: None,
                    clearance,
                });
                if let Some([lo, hi]) = f.chairs {
                    let k = rng.random_range(lo..=hi.max(lo));
                    self.chairs(rng, room, self.objects.len() - 1, side, k);
                }
                break;
            }
        }
    }

    /// A footprint for an item, and the wall it stands against (if any).
    fn propose(
        &self,
        rng: &mut impl Rng,
        room: usize,
        f: &Furniture,
    ) -> Option<(Rect, Option<Side>)> {
        let inner = self.interior(room);
        match f.place {
            Place::Wall | Place::Mounted => {
                let side: Side = rng.random_range(0..4);
                let (along, depth) = (f.size[0], f.size[1]);
                let r = match side {
                    0 | 1 => {
                        let cx = snap(
                            rng.random_range(
                                inner.x0 + along * 0.5
                                    ..=(inner.x1 - along * 0.5).max(inner.x0 + along * 0.5),
                            ),
                            0.05,
                        );
                        if side == 0 {
                            Rect::new(
                                cx - along * 0.5,
                                inner.y0,
                                cx + along * 0.5,
                                inner.y0 + depth,
                            )
                        } else {
                            Rect::new(
                                cx - along * 0.5,
                                inner.y1 - depth,
                                cx + along * 0.5,
                                inner.y1,
                            )
                        }
                    }
                    _ => {
                        let cy = snap(
                            rng.random_range(
                                inner.y0 + along * 0.5
                                    ..=(inner.y1 - along * 0.5).max(inner.y0 + along * 0.5),
                            ),
                            0.05,
                        );
                        if side == 2 {
                            Rect::new(
                                inner.x0,
                                cy - along * 0.5,
                                inner.x0 + depth,
                                cy + along * 0.5,
                            )
                        } else {
                            Rect::new(
                                inner.x1 - depth,
                                cy - along * 0.5,
                                inner.x1,
                                cy + along * 0.5,
                            )
                        }
                    }
                };
                let inside = r.x0 >= inner.x0 - 1e-4
                    && r.x1 <= inner.x1 + 1e-4
                    && r.y0 >= inner.y0 - 1e-4
                    && r.y1 <= inner.y1 + 1e-4;
                inside.then_some((r, Some(side)))
            }
            Place::Center => {
                let (w, h) = if rng.random::<bool>() {
                    (f.size[0], f.size[1])
                } else {
                    (f.size[1], f.size[0])
                };
                let m = WALKWAY + if f.chairs.is_some() { 0.55 } else { 0.0 };
                let (x0, x1) = (inner.x0 + m + w * 0.5, inner.x1 - m - w * 0.5);
                let (y0, y1) = (inner.y0 + m + h * 0.5, inner.y1 - m - h * 0.5);
                if x0 > x1 || y0 > y1 {
                    return None;
                }
                let r = Rect::centred(
                    snap(rng.random_range(x0..=x1), 0.05),
                    snap(rng.random_range(y0..=y1), 0.05),
                    w,
                    h,
                );
                Some((r, None))
            }
        }
    }

    /// Up to `k` chairs around item `t`: every free side, or the front of a
    /// wall item.
    fn chairs(&mut self, rng: &mut impl Rng, room: usize, t: usize, side: Option<Side>, k: u32) {
        let r = self.objects[t].rect;
        let (cw, cd) = (CHAIR[0], CHAIR[1]);
        let gap = 0.05;
        let mut slots: Vec<Rect> = Vec::new();
        let along = |lo: f32, hi: f32| -> Vec<f32> {
            if hi - lo >= 1.2 {
                vec![lo + (hi - lo) * 0.25, lo + (hi - lo) * 0.75]
            } else {
                vec![(lo + hi) * 0.5]
            }
        };
        // Side of the table a chair may take: 0 south, 1 north, 2 west, 3 east.
        let free_sides: Vec<u8> = match side {
            Some(0) => vec![1],
            Some(1) => vec![0],
            Some(2) => vec![3],
            Some(3) => vec![2],
            _ => vec![0, 1, 2, 3],
        };
        for s in free_sides {
            match s {
                0 => slots.extend(
                    along(r.x0, r.x1)
                        .into_iter()
                        .map(|x| Rect::centred(x, r.y0 - gap - cd * 0.5, cw, cd)),
                ),
                1 => slots.extend(
                    along(r.x0, r.x1)
                        .into_iter()
                        .map(|x| Rect::centred(x, r.y1 + gap + cd * 0.5, cw, cd)),
                ),
                2 => slots.extend(
                    along(r.y0, r.y1)
                        .into_iter()
                        .map(|y| Rect::centred(r.x0 - gap - cd * 0.5, y, cd, cw)),
                ),
                _ => slots.extend(
                    along(r.y0, r.y1)
                        .into_iter()
                        .map(|y| Rect::centred(r.x1 + gap + cd * 0.5, y, cd, cw)),
                ),
            }
        }
        slots.shuffle(rng);
        let mut placed = 0;
        for c in slots {
            if placed >= k {
                break;
            }
            if self.fits(room, &c, 0.05, Some(t)) {
                self.covered[room] += c.area();
                self.objects.push(Placed {
                    class: "Chair".into(),
                    rect: c,
                    height: CHAIR_HEIGHT,
                    elevation: None,
                    on: None,
                    clearance: 0.05,
                });
                placed += 1;
            }
        }
    }
}

/// An index drawn with the given non-negative weights (the first when all are 0).
fn weighted(rng: &mut impl Rng, weights: &[f32]) -> usize {
    let total: f32 = weights.iter().map(|w| w.max(0.0)).sum();
    if total <= 0.0 {
        return 0;
    }
    let mut x = rng.random::<f32>() * total;
    for (i, w) in weights.iter().enumerate() {
        x -= w.max(0.0);
        if x < 0.0 {
            return i;
        }
    }
    weights.len() - 1
}
