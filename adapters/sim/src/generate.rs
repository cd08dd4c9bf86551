//! Procedural worlds: seeded houses and office floors of 3 to 40 rooms (3
//! to 10 when the seed draws the count) with doors, furniture and small
//! objects, for benchmarks over many buildings; and the wide suite's kinds,
//! apartments and corridor floors.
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
//! The wide kinds follow their own placement model,
//! `adapters/sim/generate/wide.yaml`: an *apartment* is rooms opening
//! door to door with no corridor (a random spanning tree of the rooms'
//! shared walls gets doors, a few more walls get doors or openings); a
//! *corridor* floor is 5 to 12 rooms along one or both sides of a straight
//! or L-shaped corridor of up to 44 m. Their worlds hold exactly one
//! instance of the target (distractors never are of the target's class or
//! of a class counting as it), most often on a shelving unit or cabinet
//! 0.6 to 0.96 m high and set back from its front edge.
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
/// The embedded placement model of the wide kinds (apartment, corridor).
pub const WIDE_PLACEMENT_YAML: &str = include_str!("../generate/wide.yaml");
/// Longest corridor of a corridor floor, metres (the legs of an L summed).
pub const MAX_CORRIDOR: f32 = 44.0;
/// Fewest rooms a generated world has.
pub const MIN_ROOMS: u32 = 3;
/// Most rooms a generated house or office floor has (when asked for).
pub const MAX_ROOMS: u32 = 40;
/// Most rooms of a house or office floor whose room count is drawn from
/// the seed (no `rooms` given): the worlds of every seed stay what they
/// were when 10 was the most there could be.
pub const MAX_DRAWN_ROOMS: u32 = 10;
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
    /// Rooms door to door, no corridor (wide placement model).
    Apartment,
    /// Rooms along a straight or L-shaped corridor (wide placement model).
    Corridor,
}

impl Kind {
    pub const ALL: [Kind; 4] = [Kind::House, Kind::Office, Kind::Apartment, Kind::Corridor];

    pub fn name(&self) -> &'static str {
        match self {
            Kind::House => "house",
            Kind::Office => "office",
            Kind::Apartment => "apartment",
            Kind::Corridor => "corridor",
        }
    }

    /// The room counts `GenerateOptions::rooms` may ask for: rooms
    /// including corridors for house and office, rooms along the corridor
    /// (the corridor not counted) for a corridor floor.
    pub fn rooms_range(&self) -> std::ops::RangeInclusive<u32> {
        match self {
            Kind::House | Kind::Office => MIN_ROOMS..=MAX_ROOMS,
            Kind::Apartment => 3..=9,
            Kind::Corridor => 5..=12,
        }
    }

    /// The room counts drawn from the seed when none is asked for.
    pub fn drawn_rooms_range(&self) -> std::ops::RangeInclusive<u32> {
        match self {
            Kind::House | Kind::Office => MIN_ROOMS..=MAX_DRAWN_ROOMS,
            _ => self.rooms_range(),
        }
    }

    /// Drawn from the wide placement model (`generate/wide.yaml`).
    pub fn is_wide(&self) -> bool {
        matches!(self, Kind::Apartment | Kind::Corridor)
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
            "apartment" => Ok(Kind::Apartment),
            "corridor" => Ok(Kind::Corridor),
            _ => Err(GenerateError::UnknownKind(s.to_string())),
        }
    }
}

/// What to generate.
#[derive(Debug, Clone, PartialEq)]
pub struct GenerateOptions {
    pub kind: Kind,
    pub seed: u64,
    /// Rooms including corridors, 3..=40; drawn from the seed (3..=10) when `None`.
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
    #[error("unknown world kind {0:?} (known: house, office, apartment, corridor)")]
    UnknownKind(String),
    #[error("rooms: {rooms} is out of range for {kind} ({min}..={max})")]
    RoomsOutOfRange {
        rooms: u32,
        kind: Kind,
        min: u32,
        max: u32,
    },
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
    /// One instance of the target only: no other small object of its class
    /// or of a class listed here for it (`Cup: [Mug]`: a mug counts as a cup).
    #[serde(default)]
    single_target: Option<SingleTarget>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SingleTarget {
    #[serde(default)]
    counts_as: BTreeMap<String, Vec<String>>,
    /// Supports against a wall on which the target stands set back from
    /// the front edge, by `setback` metres (drawn in the range).
    #[serde(default)]
    set_back_on: Vec<String>,
    #[serde(default)]
    setback: Option<[f32; 2]>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Layouts {
    #[serde(default)]
    house: Option<ZoneMix>,
    #[serde(default)]
    office: Option<ZoneMix>,
    #[serde(default)]
    apartment: Option<ZoneMix>,
    #[serde(default)]
    corridor: Option<ZoneMix>,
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
    /// Drawn height in `[min, max]` instead of `height`, per item.
    #[serde(default)]
    heights: Option<[f32; 2]>,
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
    /// The wide kinds' model and its file.
    wide: PlacementModel,
    wide_file: String,
}

fn parse_model(src: &str, file: &str) -> Result<PlacementModel, GenerateError> {
    serde_saphyr::from_str(src).map_err(|e| {
        let (line, column, message) = crate::world::yaml_error_parts(&e);
        GenerateError::ModelParse {
            file: file.to_string(),
            line,
            column,
            message,
        }
    })
}

/// [`Generator::generate`] with the embedded placement model.
pub fn generate(options: &GenerateOptions) -> Result<World, GenerateError> {
    Generator::embedded()?.generate(options)
}

impl Generator {
    /// The embedded `adapters/sim/generate/placement.yaml` (and `wide.yaml`).
    pub fn embedded() -> Result<Generator, GenerateError> {
        Generator::from_yaml_str(PLACEMENT_YAML, "adapters/sim/generate/placement.yaml")
    }

    /// Parses and checks a placement model for house and office (`file`
    /// labels messages; the wide kinds keep the embedded `wide.yaml`): every
    /// class needs a colour in the default palette, numbers must make sense.
    pub fn from_yaml_str(src: &str, file: &str) -> Result<Generator, GenerateError> {
        let wide_file = "adapters/sim/generate/wide.yaml";
        let g = Generator {
            model: parse_model(src, file)?,
            file: file.to_string(),
            wide: parse_model(WIDE_PLACEMENT_YAML, wide_file)?,
            wide_file: wide_file.to_string(),
        };
        g.check(&g.model, &g.file, &Palette::default())?;
        g.check(&g.wide, &g.wide_file, &Palette::default())?;
        Ok(g)
    }

    fn model_for(&self, kind: Kind) -> &PlacementModel {
        if kind.is_wide() {
            &self.wide
        } else {
            &self.model
        }
    }

    fn check(
        &self,
        model: &PlacementModel,
        file: &str,
        palette: &Palette,
    ) -> Result<(), GenerateError> {
        let invalid = |field: String, problem: &str| GenerateError::ModelInvalid {
            file: file.to_string(),
            field,
            problem: problem.to_string(),
        };
        let coloured = |c: &str| palette.class_index(c).is_some();
        for (zone, items) in &model.furniture {
            if !Zone::ALL.iter().any(|z| z.name() == zone) {
                return Err(invalid(format!("furniture.{zone}"), "not a zone"));
            }
            for (i, f) in items.iter().enumerate() {
                let field = |s: &str| format!("furniture.{zone}[{i}] ({}).{s}", f.class);
                if !coloured(&f.class) {
                    return Err(invalid(field("class"), "no colour in the palette"));
                }
                if !(0.0..=1.0).contains(&f.p) {
                    return Err(invalid(field("p"), "must be in 0..1"));
                }
                if f.count[0] > f.count[1] || f.count[1] > 10 {
                    return Err(invalid(field("count"), "needs min <= max <= 10"));
                }
                if !(f.size.iter().all(|s| *s > 0.0 && *s < 5.0) && f.height > 0.0) {
                    return Err(invalid(field("size"), "sizes must be in 0..5 m"));
                }
                if f.place == Place::Mounted && f.elevation.is_none() {
                    return Err(invalid(field("elevation"), "a mounted item needs one"));
                }
            }
        }
        for (i, o) in model.objects.iter().enumerate() {
            let field = |s: &str| format!("objects[{i}] ({}).{s}", o.class);
            if !coloured(&o.class) {
                return Err(invalid(field("class"), "no colour in the palette"));
            }
            for (s, p) in &o.on {
                if !coloured(s) {
                    return Err(invalid(field("on"), &format!("{s}: no colour")));
                }
                if !(0.0..=1.0).contains(p) {
                    return Err(invalid(field("on"), &format!("{s}: must be in 0..1")));
                }
            }
        }
        for (i, t) in model.targets.iter().enumerate() {
            if !model.objects.iter().any(|o| o.class == t.class) {
                return Err(invalid(
                    format!("targets[{i}] ({})", t.class),
                    "not one of `objects`",
                ));
            }
        }
        if model.targets.is_empty() {
            return Err(invalid("targets".into(), "needs at least one class"));
        }
        for (zone, items) in &model.furniture {
            for (i, f) in items.iter().enumerate() {
                if let Some([lo, hi]) = f.heights {
                    if !(lo > 0.0 && lo <= hi && hi < 5.0) {
                        return Err(invalid(
                            format!("furniture.{zone}[{i}] ({}).heights", f.class),
                            "needs 0 < min <= max < 5 m",
                        ));
                    }
                }
            }
        }
        if let Some(st) = &model.single_target {
            if let Some([lo, hi]) = st.setback {
                if !(lo >= 0.0 && lo <= hi && hi < 1.0) {
                    return Err(invalid(
                        "single_target.setback".into(),
                        "needs 0 <= min <= max < 1 m",
                    ));
                }
            }
            for c in st.counts_as.values().flatten().chain(&st.set_back_on) {
                if !coloured(c) {
                    return Err(invalid(
                        format!("single_target: {c}"),
                        "no colour in the palette",
                    ));
                }
            }
        }
        Ok(())
    }

    /// The classes that can be targets (the model's small objects).
    pub fn target_classes(&self) -> Vec<String> {
        self.target_classes_of(Kind::House)
    }

    /// The classes that can be targets in a world of `kind`.
    pub fn target_classes_of(&self, kind: Kind) -> Vec<String> {
        let m = self.model_for(kind);
        m.objects.iter().map(|o| o.class.clone()).collect()
    }

    /// One world for the options. Deterministic per options.
    pub fn generate(&self, options: &GenerateOptions) -> Result<World, GenerateError> {
        let kind_tag = match options.kind {
            Kind::House => 0x0068_6f75_7365_u64,
            Kind::Office => 0x6f66_6669_6365_u64,
            Kind::Apartment => 0x6170_6172_746d_u64,
            Kind::Corridor => 0x636f_7272_6964_u64,
        };
        let model = self.model_for(options.kind);
        let mut rng = ChaCha8Rng::seed_from_u64(options.seed ^ kind_tag.rotate_left(17));
        let range = options.kind.rooms_range();
        let rooms = match options.rooms {
            Some(r) if range.contains(&r) => r,
            Some(r) => {
                return Err(GenerateError::RoomsOutOfRange {
                    rooms: r,
                    kind: options.kind,
                    min: *range.start(),
                    max: *range.end(),
                })
            }
            None => rng.random_range(options.kind.drawn_rooms_range()),
        };
        let target = match &options.target {
            Some(t) => {
                if !model.objects.iter().any(|o| &o.class == t) {
                    return Err(GenerateError::UnknownTarget {
                        class: t.clone(),
                        known: self.target_classes_of(options.kind),
                    });
                }
                t.clone()
            }
            None => {
                let w: Vec<f32> = model.targets.iter().map(|t| t.weight).collect();
                model.targets[weighted(&mut rng, &w)].class.clone()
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
                Kind::Apartment => apartment_plan(&mut rng, rooms as usize),
                Kind::Corridor => corridor_plan(&mut rng, rooms as usize),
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
        let model = self.model_for(options.kind);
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
            "generated {} (seed {}, {} rooms) by geosem-sim's generator; placement model: {}",
            options.kind,
            options.seed,
            plan.rooms.len(),
            if options.kind.is_wide() {
                &self.wide_file
            } else {
                "adapters/sim/generate/placement.yaml"
            }
        ));
        world.walls.push(Wall {
            id: "outer".into(),
            from: None,
            to: None,
            points: Some(plan.outline.clone().unwrap_or_else(|| {
                vec![
                    [plan.outer.x0, plan.outer.y0],
                    [plan.outer.x1, plan.outer.y0],
                    [plan.outer.x1, plan.outer.y1],
                    [plan.outer.x0, plan.outer.y1],
                ]
            })),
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
        // Doors and openings are the same gaps, told apart by their list.
        let gaps = |kind: &str, gaps: &[Door]| -> Vec<Gap> {
            gaps.iter()
                .enumerate()
                .map(|(i, d)| Gap {
                    id: format!("{kind}-{i}"),
                    at: d.at,
                    width: d.width,
                    height: None,
                })
                .collect()
        };
        world.doors.extend(gaps("door", &plan.doors));
        world.openings.extend(gaps("opening", &plan.openings));
        let mut layout = Layout::new(plan);
        for (i, (r, z)) in plan.rooms.iter().zip(&zones).enumerate() {
            world.rooms.push(Room {
                id: format!("room-{i}-{}", z.name().to_lowercase()),
                zone: *z,
                rect: Some([r.x0, r.y0, r.x1, r.y1]),
                polygon: None,
            });
            if let Some(items) = model.furniture.get(z.name()) {
                for f in items {
                    layout.furnish_room(rng, i, f);
                }
            }
        }
        let mut objects = layout.objects;
        // A single target: no distractor of its class or of one counting as it.
        let skip: Vec<&str> = match &model.single_target {
            Some(st) => std::iter::once(target)
                .chain(
                    st.counts_as
                        .get(target)
                        .into_iter()
                        .flatten()
                        .map(String::as_str),
                )
                .collect(),
            None => Vec::new(),
        };
        self.place_small_objects(model, rng, &mut objects, &skip);
        if !objects.iter().any(|o| o.class == target)
            && !self.force_target(model, rng, &mut objects, target)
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
        match world.validate_structure() {
            Ok(()) => {}
            // The wide kinds draw the start next; the placeholder in the
            // first room's corner may stand in furniture.
            Err(WorldError::Invalid {
                problem: crate::world::Problem::RobotInCollision(_),
                ..
            }) if options.kind.is_wide() => {}
            Err(_) => return Ok(None),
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
        let layouts = &self.model_for(kind).layouts;
        let mix = match kind {
            Kind::House => &layouts.house,
            Kind::Office => &layouts.office,
            Kind::Apartment => &layouts.apartment,
            Kind::Corridor => &layouts.corridor,
        };
        let fallback = ZoneMix {
            first: Vec::new(),
            smallest: None,
            rest: Vec::new(),
        };
        let mix = mix.as_ref().unwrap_or(&fallback);
        let mut zones = vec![None; plan.rooms.len()];
        for &c in &plan.corridors {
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

    /// Small objects on the supports the model allows, each with the
    /// model's probability per support instance.
    /// Classes in `skip` are not placed (a single target's class).
    fn place_small_objects(
        &self,
        model: &PlacementModel,
        rng: &mut ChaCha8Rng,
        objects: &mut Vec<Placed>,
        skip: &[&str],
    ) {
        let supports = objects.len();
        for s in 0..supports {
            if objects[s].elevation.is_some() || objects[s].on.is_some() {
                continue;
            }
            let mut here: Vec<Rect> = Vec::new();
            for def in &model.objects {
                let Some(&p) = def.on.get(&objects[s].class) else {
                    continue;
                };
                if skip.contains(&def.class.as_str()) {
                    continue;
                }
                if here.len() >= 4 || rng.random::<f32>() >= p {
                    continue;
                }
                if let Some(r) = place_on(rng, &objects[s].rect, def.size, &here) {
                    here.push(r);
                    objects.push(Placed::small(def, r, s));
                }
            }
        }
    }

    /// One target instance on a support the model allows for it.
    /// On a support the model names in `single_target.set_back_on`, the
    /// target stands set back from the front edge.
    fn force_target(
        &self,
        model: &PlacementModel,
        rng: &mut ChaCha8Rng,
        objects: &mut Vec<Placed>,
        target: &str,
    ) -> bool {
        let Some(def) = model.objects.iter().find(|o| o.class == target) else {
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
        let mut candidates = candidates;
        let w: Vec<f32> = candidates.iter().map(|c| c.1).collect();
        let s = candidates[weighted(rng, &w)].0;
        if model.single_target.is_some() {
            // A single target goes somewhere: the drawn support, else the
            // next drawn from the rest.
            let mut s = s;
            loop {
                if self.place_target_on(model, rng, objects, def, s) {
                    return true;
                }
                candidates.retain(|c| c.0 != s);
                if candidates.is_empty() {
                    return false;
                }
                let w: Vec<f32> = candidates.iter().map(|c| c.1).collect();
                s = candidates[weighted(rng, &w)].0;
            }
        }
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

    /// The single target on support `s`: set back from the front edge on
    /// the supports the model names, anywhere on the others.
    fn place_target_on(
        &self,
        model: &PlacementModel,
        rng: &mut ChaCha8Rng,
        objects: &mut Vec<Placed>,
        def: &SmallObject,
        s: usize,
    ) -> bool {
        let here: Vec<Rect> = objects
            .iter()
            .filter(|o| o.on == Some(s))
            .map(|o| o.rect)
            .collect();
        let set_back = model.single_target.as_ref().and_then(|st| {
            let on = st.set_back_on.contains(&objects[s].class);
            st.setback.filter(|_| on)
        });
        let placed = match (set_back, objects[s].side) {
            (Some(range), Some(side)) => {
                place_set_back(rng, &objects[s].rect, side, def.size, range, &here)
            }
            _ => place_on(rng, &objects[s].rect, def.size, &here),
        };
        match placed {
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
    /// Clear width, metres.
    width: f32,
}

/// Rooms, interior walls and doors of a floor.
#[derive(Debug, Clone)]
struct Plan {
    outer: Rect,
    /// The outer wall when it is not `outer`'s rectangle (an L).
    outline: Option<Vec<[f32; 2]>>,
    rooms: Vec<Rect>,
    walls: Vec<([f32; 2], [f32; 2])>,
    doors: Vec<Door>,
    /// Gaps without a door frame.
    openings: Vec<Door>,
    /// Rooms that are the corridor (an L's two legs are two).
    corridors: Vec<usize>,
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
    let (rooms, splits) = bsp_rooms(rng, k, outer)?;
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
                width: DOOR_WIDTH,
            });
        }
    }
    Some(Plan {
        outer,
        outline: None,
        rooms,
        walls,
        doors,
        openings: Vec::new(),
        corridors: Vec::new(),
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
            width: DOOR_WIDTH,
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
            width: DOOR_WIDTH,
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
                    width: DOOR_WIDTH,
                });
            }
        }
    }
    Some(Plan {
        outer: Rect::new(0.0, 0.0, w, h),
        outline: None,
        rooms,
        walls,
        doors,
        openings: Vec::new(),
        corridors: vec![corridor],
    })
}

// ------------------------------------------------- wide kinds' floor plans

/// A wall segment: `(vertical, at, lo, hi)`, the line `x = at` or `y = at`
/// from `lo` to `hi`.
type Segment = (bool, f32, f32, f32);

/// The wall two rectangles share, when it is longer than 1 mm.
fn shared_wall(a: &Rect, b: &Rect) -> Option<Segment> {
    let eq = |p: f32, q: f32| (p - q).abs() < 1e-3;
    let vertical = if eq(a.x1, b.x0) {
        Some(a.x1)
    } else if eq(b.x1, a.x0) {
        Some(a.x0)
    } else {
        None
    };
    if let Some(x) = vertical {
        let (lo, hi) = (a.y0.max(b.y0), a.y1.min(b.y1));
        if hi - lo > 1e-3 {
            return Some((true, x, lo, hi));
        }
    }
    let horizontal = if eq(a.y1, b.y0) {
        Some(a.y1)
    } else if eq(b.y1, a.y0) {
        Some(a.y0)
    } else {
        None
    };
    let y = horizontal?;
    let (lo, hi) = (a.x0.max(b.x0), a.x1.min(b.x1));
    (hi - lo > 1e-3).then_some((false, y, lo, hi))
}

/// A gap of `width` on a shared wall, its centre on the grid and a quarter
/// metre of wall left on either side; `None` when the wall is too short.
fn gap_on(rng: &mut impl Rng, wall: (bool, f32, f32, f32), width: f32) -> Option<Door> {
    let (vertical, t, lo, hi) = wall;
    let m = width * 0.5 + 0.25;
    let c = grid_in(rng, lo + m, hi - m, GRID)?;
    Some(Door {
        at: if vertical { [t, c] } else { [c, t] },
        along_x: !vertical,
        width,
    })
}

/// Interior walls of a tiling: every wall shared by two rectangles that
/// are not the same room (`region[i]`: the room rectangle `i` belongs to).
fn tiling_walls(rects: &[Rect], region: &[usize]) -> Vec<([f32; 2], [f32; 2])> {
    let mut walls = Vec::new();
    for i in 0..rects.len() {
        for j in i + 1..rects.len() {
            if region[i] == region[j] {
                continue;
            }
            if let Some((vertical, t, lo, hi)) = shared_wall(&rects[i], &rects[j]) {
                walls.push(if vertical {
                    ([t, lo], [t, hi])
                } else {
                    ([lo, t], [hi, t])
                });
            }
        }
    }
    walls
}

/// Smallest wall a door goes into: the door and a quarter metre each side.
const DOOR_WALL: f32 = DOOR_WIDTH + 0.5;
/// Clear width of a generated opening (no door frame), metres.
const OPENING_WIDTH: f32 = 1.25;

fn find(parent: &mut [usize], i: usize) -> usize {
    let mut r = i;
    while parent[r] != r {
        r = parent[r];
    }
    parent[i] = r;
    r
}

/// An apartment: rooms from a binary space partition, no corridor; a random
/// spanning tree of the walls the rooms share gets doors (now and then an
/// opening instead), and a few other shared walls get one too.
fn apartment_plan(rng: &mut impl Rng, k: usize) -> Option<Plan> {
    let area = k as f32 * rng.random_range(9.0..15.0);
    let aspect: f32 = rng.random_range(1.0..1.8);
    let w = snap((area * aspect).sqrt(), 0.5).max(2.0 * MIN_SIDE);
    let h = snap(area / w, 0.5).max(MIN_SIDE + 1.5);
    let outer = Rect::new(0.0, 0.0, w, h);
    let (rooms, _) = bsp_rooms(rng, k, outer)?;
    let region: Vec<usize> = (0..rooms.len()).collect();
    let walls = tiling_walls(&rooms, &region);
    // Walls long enough for a door, in random order.
    let mut edges: Vec<(usize, usize, Segment)> = Vec::new();
    for i in 0..rooms.len() {
        for j in i + 1..rooms.len() {
            if let Some(sw) = shared_wall(&rooms[i], &rooms[j]) {
                if sw.3 - sw.2 >= DOOR_WALL {
                    edges.push((i, j, sw));
                }
            }
        }
    }
    edges.shuffle(rng);
    let mut parent: Vec<usize> = (0..rooms.len()).collect();
    let mut doors = Vec::new();
    let mut openings = Vec::new();
    let mut extra = rng.random_range(1..=3u32);
    for (i, j, sw) in edges {
        let (a, b) = (find(&mut parent, i), find(&mut parent, j));
        let tree = a != b;
        if !tree {
            if extra == 0 || rng.random::<f32>() >= 0.5 {
                continue;
            }
            extra -= 1;
        }
        let open = sw.3 - sw.2 >= OPENING_WIDTH + 0.5 && rng.random::<f32>() < 0.3;
        if open {
            openings.push(gap_on(rng, sw, OPENING_WIDTH)?);
        } else {
            doors.push(gap_on(rng, sw, DOOR_WIDTH)?);
        }
        if tree {
            parent[a] = b;
        }
    }
    let root = find(&mut parent, 0);
    if (0..rooms.len()).any(|i| find(&mut parent, i) != root) {
        return None;
    }
    Some(Plan {
        outer,
        outline: None,
        rooms,
        walls,
        doors,
        openings,
        corridors: Vec::new(),
    })
}

/// Splits `outer` into `k` rooms, largest first, on the 0.5 m grid.
fn bsp_rooms(rng: &mut impl Rng, k: usize, outer: Rect) -> Option<(Vec<Rect>, Vec<Segment>)> {
    let mut rooms = vec![outer];
    let mut splits: Vec<Segment> = Vec::new();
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
    Some((rooms, splits))
}

/// `n + 1` cut points from 0, pieces of `lo..hi` metres (on the 0.5 m
/// grid, at least [`MIN_SIDE`]).
fn widths(rng: &mut impl Rng, n: usize, lo: f32, hi: f32) -> Vec<f32> {
    let mut xs = vec![0.0f32];
    for _ in 0..n {
        let last = xs[xs.len() - 1];
        let w = rng.random_range(lo..hi.max(lo + 0.1));
        xs.push(last + snap(w, 0.5).max(MIN_SIDE));
    }
    xs
}

/// Splits `[a, b]` into `n` parts of roughly equal length on the 0.5 m grid.
fn even_splits(rng: &mut impl Rng, a: f32, b: f32, n: usize) -> Option<Vec<f32>> {
    let mut xs = vec![a];
    for j in 1..n {
        let ideal = a + (b - a) * j as f32 / n as f32;
        xs.push(snap(ideal + rng.random_range(-0.5..0.5), 0.5));
    }
    xs.push(b);
    (!xs.windows(2).any(|p| p[1] - p[0] < MIN_SIDE)).then_some(xs)
}

/// A corridor floor: `n` rooms along one or both sides of a straight
/// corridor, or along an L-shaped one (rooms outside the L, and inside it
/// when both sides are used); every room has a door onto the corridor, now
/// and then one to its neighbour. The corridor is at most
/// [`MAX_CORRIDOR`] metres long.
fn corridor_plan(rng: &mut impl Rng, n: usize) -> Option<Plan> {
    let n = n.max(2);
    let c = snap(rng.random_range(1.5..2.5), 0.5);
    let ds = snap(rng.random_range(3.5..5.5), 0.5);
    let dn = snap(rng.random_range(3.5..5.5), 0.5);
    let l_shaped = rng.random::<f32>() < 0.5;
    // Rooms inside an L too only when there are enough to go round.
    let both = rng.random::<f32>() < 0.6 && (!l_shaped || n >= 7);
    // (rect, region): region 0 and 1 are the corridor's pieces.
    let mut rects: Vec<Rect> = Vec::new();
    let outline;
    let outer;
    if !l_shaped {
        let (ns, nn) = if both { (n.div_ceil(2), n / 2) } else { (n, 0) };
        let hi = (MAX_CORRIDOR / ns as f32).clamp(MIN_SIDE + 0.5, 5.0);
        let xs = widths(rng, ns, 3.0, hi);
        let len = xs[xs.len() - 1];
        if len > MAX_CORRIDOR {
            return None;
        }
        rects.push(Rect::new(0.0, ds, len, ds + c));
        for p in xs.windows(2) {
            rects.push(Rect::new(p[0], 0.0, p[1], ds));
        }
        let top = if nn > 0 {
            let xn = even_splits(rng, 0.0, len, nn)?;
            for p in xn.windows(2) {
                rects.push(Rect::new(p[0], ds + c, p[1], ds + c + dn));
            }
            ds + c + dn
        } else {
            ds + c
        };
        outer = Rect::new(0.0, 0.0, len, top);
        outline = None;
    } else {
        // Leg A along x (rooms south of it, and north when both sides),
        // leg B up along y at its east end (rooms east, and west above
        // leg A's north rooms when both sides).
        let de = snap(rng.random_range(3.5..5.5), 0.5);
        let (na, nb, na_in, nb_in) = if both {
            let a = n.div_ceil(4).max(1) + 1;
            let b = n.div_ceil(4).max(1);
            let a_in = ((n - a - b) / 2).max(1);
            (a, b, a_in, n.saturating_sub(a + b + a_in))
        } else {
            let a = n.div_ceil(2);
            (a, n - a, 0, 0)
        };
        let xs = widths(rng, na, 3.0, 5.0);
        let xa = xs[xs.len() - 1] - c; // leg B's west side
        if xa < MIN_SIDE {
            return None;
        }
        let y0 = ds + c + if na_in > 0 { dn } else { 0.0 };
        // The first east room spans leg A's south rooms (0..ds) and its own
        // width beyond, so its wall onto leg B is long enough for a door.
        let ys: Vec<f32> = widths(rng, nb, 3.0, 5.0)
            .into_iter()
            .enumerate()
            .map(|(k, y)| if k >= 1 { y + ds } else { y })
            .collect();
        // East rooms from y = 0 (the first one also beside leg A's last
        // south room); leg B runs from ds to the top.
        let top = ys[ys.len() - 1].max(y0 + MIN_SIDE * nb_in.max(1) as f32);
        if xa + (top - ds) > MAX_CORRIDOR || ys.len() > 1 && ys[1] < ds + DOOR_WALL {
            return None;
        }
        rects.push(Rect::new(0.0, ds, xa, ds + c));
        rects.push(Rect::new(xa, ds, xa + c, top));
        for p in xs.windows(2) {
            rects.push(Rect::new(p[0], 0.0, p[1], ds));
        }
        let mut ye: Vec<f32> = ys.clone();
        if let Some(last) = ye.last_mut() {
            *last = top;
        }
        for p in ye.windows(2) {
            rects.push(Rect::new(xa + c, p[0], xa + c + de, p[1]));
        }
        let mut west = xa;
        if na_in > 0 {
            let dw = snap(rng.random_range(3.5..5.0), 0.5).min(xa);
            west = xa - dw;
            let xn = even_splits(rng, 0.0, xa, na_in)?;
            for p in xn.windows(2) {
                rects.push(Rect::new(p[0], ds + c, p[1], y0));
            }
            if nb_in > 0 {
                let yw = even_splits(rng, y0, top, nb_in)?;
                for p in yw.windows(2) {
                    rects.push(Rect::new(west, p[0], xa, p[1]));
                }
            } else {
                west = xa;
            }
        }
        let east = xa + c + de;
        outer = Rect::new(0.0, 0.0, east, top);
        outline = Some(if west < xa {
            vec![
                [0.0, 0.0],
                [east, 0.0],
                [east, top],
                [west, top],
                [west, y0],
                [0.0, y0],
            ]
        } else {
            vec![
                [0.0, 0.0],
                [east, 0.0],
                [east, top],
                [xa, top],
                [xa, y0],
                [0.0, y0],
            ]
        });
    }
    let pieces = if l_shaped { 2 } else { 1 };
    // The corridor's pieces are one room (region 0); rooms keep their index.
    let region: Vec<usize> = (0..rects.len())
        .map(|i| if i < pieces { 0 } else { i })
        .collect();
    let walls = tiling_walls(&rects, &region);
    let mut doors = Vec::new();
    for i in pieces..rects.len() {
        // The room's longest wall onto the corridor gets its door.
        let best = (0..pieces)
            .filter_map(|k| shared_wall(&rects[i], &rects[k]))
            .max_by(|a, b| (a.3 - a.2).total_cmp(&(b.3 - b.2)))?;
        doors.push(gap_on(rng, best, DOOR_WIDTH)?);
        for j in i + 1..rects.len() {
            if let Some(sw) = shared_wall(&rects[i], &rects[j]) {
                if sw.3 - sw.2 >= DOOR_WALL + 0.5 && rng.random::<f32>() < 0.15 {
                    if let Some(d) = gap_on(rng, sw, DOOR_WIDTH) {
                        doors.push(d);
                    }
                }
            }
        }
    }
    Some(Plan {
        outer,
        outline,
        rooms: rects,
        walls,
        doors,
        openings: Vec::new(),
        corridors: (0..pieces).collect(),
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
    /// The wall it stands against, if any.
    side: Option<Side>,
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
            side: None,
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

/// A small object's footprint on a support standing against wall `side`,
/// its front edge `setback` metres (drawn in the range, as far as the
/// support's depth allows) behind the support's front edge; anywhere along
/// the support.
fn place_set_back(
    rng: &mut impl Rng,
    support: &Rect,
    side: Side,
    size: [f32; 2],
    setback: [f32; 2],
    others: &[Rect],
) -> Option<Rect> {
    for _ in 0..8 {
        let (a, d) = if rng.random::<bool>() {
            (size[0], size[1])
        } else {
            (size[1], size[0])
        };
        let m = 0.03;
        // Along the wall and into the depth of the support.
        let (along_lo, along_hi, depth) = match side {
            0 | 1 => (support.x0, support.x1, support.h()),
            _ => (support.y0, support.y1, support.w()),
        };
        let most = depth - d - m;
        if most < setback[0] || along_hi - along_lo < a + 2.0 * m {
            continue;
        }
        let back = snap(rng.random_range(setback[0]..=setback[1].min(most)), 0.01);
        let c = snap(
            rng.random_range(along_lo + a * 0.5 + m..=along_hi - a * 0.5 - m),
            0.01,
        );
        // The centre across the depth, measured from the front edge.
        let across = back + d * 0.5;
        let r = match side {
            // Against the south wall: the front edge is north (y1).
            0 => Rect::centred(c, support.y1 - across, a, d),
            1 => Rect::centred(c, support.y0 + across, a, d),
            // Against the west wall: the front edge is east (x1).
            2 => Rect::centred(support.x1 - across, c, d, a),
            _ => Rect::centred(support.x0 + across, c, d, a),
        };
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
            .chain(&plan.openings)
            .map(|d| {
                let (along, across) = (d.width * 0.5 + 0.45, 1.1);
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
                            side,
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
                let height = match f.heights {
                    Some([lo, hi]) => snap(rng.random_range(lo..=hi), 0.01),
                    None => f.height,
                };
                self.objects.push(Placed {
                    class: f.class.clone(),
                    rect,
                    height,
                    elevation: None,
                    on: None,
                    clearance,
                    side,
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
                    side: None,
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
