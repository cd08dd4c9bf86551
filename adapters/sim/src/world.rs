//! World files: the YAML schema of a simulated building, its validation, and
//! the embedded worlds shipped in the binary.
//!
//! A world is rooms (zones, for pictures and ground truth), walls (segments
//! with a thickness) cut by doors and openings, objects (class, footprint,
//! height, yaw, and optionally the object they stand on), the robot (start
//! pose, body, actuation) and its camera, and the task (target class,
//! success distance, step limit). Coordinates are metres in a right-handed
//! world frame (x east, y north), angles in the file are degrees
//! counter-clockwise from +x.
//!
//! ```yaml
//! target: Cup
//! robot: { start: { x: 1.0, y: 1.0, yaw: 90 } }
//! rooms:
//!   - { id: kitchen, zone: Kitchen, rect: [0, 0, 4, 3] }
//! walls:
//!   - { id: outer, points: [[0, 0], [4, 0], [4, 3], [0, 3]], closed: true }
//! doors:
//!   - { id: d1, at: [2, 3], width: 1.0 }
//! objects:
//!   - { id: table-1, class: Table, at: [2, 1.5], size: [1.2, 0.8], height: 0.75 }
//!   - { id: cup-1, class: Cup, at: [2, 1.5], size: [0.08, 0.08], height: 0.1, on: table-1 }
//! ```
//!
//! Every struct denies unknown fields. [`World::from_yaml_str`] parses and
//! validates; every error is a [`WorldError`] that names the world file, the
//! line (and column when the YAML parser knows it) and the field, and no
//! input makes it panic.

use crate::geometry::{Obb, Vec2};
use serde::{Deserialize, Serialize};
use serde_saphyr::Spanned;
use std::collections::{HashMap, HashSet};
use std::fmt;
use std::path::Path;

/// The zone kind of a room, as the ontology names zones.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Zone {
    Kitchen,
    LivingRoom,
    DiningRoom,
    Bedroom,
    Bathroom,
    Office,
    Corridor,
    VideoConferenceRoom,
    Pantry,
    SecurityRoom,
    Hallway,
    Storage,
}

impl Zone {
    /// Every zone kind, for generators and legends.
    pub const ALL: [Zone; 12] = [
        Zone::Kitchen,
        Zone::LivingRoom,
        Zone::DiningRoom,
        Zone::Bedroom,
        Zone::Bathroom,
        Zone::Office,
        Zone::Corridor,
        Zone::VideoConferenceRoom,
        Zone::Pantry,
        Zone::SecurityRoom,
        Zone::Hallway,
        Zone::Storage,
    ];

    /// The ontology local name (`Kitchen`, `VideoConferenceRoom`).
    pub fn name(&self) -> &'static str {
        match self {
            Zone::Kitchen => "Kitchen",
            Zone::LivingRoom => "LivingRoom",
            Zone::DiningRoom => "DiningRoom",
            Zone::Bedroom => "Bedroom",
            Zone::Bathroom => "Bathroom",
            Zone::Office => "Office",
            Zone::Corridor => "Corridor",
            Zone::VideoConferenceRoom => "VideoConferenceRoom",
            Zone::Pantry => "Pantry",
            Zone::SecurityRoom => "SecurityRoom",
            Zone::Hallway => "Hallway",
            Zone::Storage => "Storage",
        }
    }
}

impl fmt::Display for Zone {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A room: a zone kind over a floor area. Give exactly one of `rect`
/// (`[x0, y0, x1, y1]`) or `polygon` (`[[x, y], ...]`, at least 3 points).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Room {
    pub id: String,
    pub zone: Zone,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rect: Option<[f32; 4]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polygon: Option<Vec<[f32; 2]>>,
}

impl Room {
    /// The room outline as a polygon (the rectangle's corners
    /// counter-clockwise when given as `rect`).
    pub fn outline(&self) -> Vec<Vec2> {
        if let Some([x0, y0, x1, y1]) = self.rect {
            let (x0, x1) = (x0.min(x1), x0.max(x1));
            let (y0, y1) = (y0.min(y1), y0.max(y1));
            return vec![
                Vec2::new(x0, y0),
                Vec2::new(x1, y0),
                Vec2::new(x1, y1),
                Vec2::new(x0, y1),
            ];
        }
        self.polygon
            .as_ref()
            .map(|p| p.iter().map(|q| Vec2::new(q[0], q[1])).collect())
            .unwrap_or_default()
    }

    /// Whether the point lies inside the room (even-odd rule).
    pub fn contains(&self, p: Vec2) -> bool {
        crate::geometry::point_in_polygon(p, &self.outline())
    }
}

/// A wall: one segment (`from`, `to`) or a polyline (`points`, optionally
/// `closed`), `thickness` metres thick (default 0.1), as tall as the world's
/// `wall_height`. Doors and openings cut gaps into whichever wall they lie on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    pub id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<[f32; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to: Option<[f32; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<[f32; 2]>>,
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub closed: bool,
    #[serde(default = "default_wall_thickness")]
    pub thickness: f32,
}

impl Wall {
    /// The wall's straight segments, in order.
    pub fn segments(&self) -> Vec<(Vec2, Vec2)> {
        let mut out = Vec::new();
        if let (Some(a), Some(b)) = (self.from, self.to) {
            out.push((Vec2::new(a[0], a[1]), Vec2::new(b[0], b[1])));
        }
        if let Some(points) = &self.points {
            let pts: Vec<Vec2> = points.iter().map(|p| Vec2::new(p[0], p[1])).collect();
            for w in pts.windows(2) {
                out.push((w[0], w[1]));
            }
            if self.closed && pts.len() > 2 {
                out.push((pts[pts.len() - 1], pts[0]));
            }
        }
        out
    }
}

/// A door or an opening: a gap of `width` metres (the clear passage) centred
/// at `at`, which must lie on a wall. A door has a visible frame (two posts
/// and a lintel at `height`, class `Door`); an opening has a differently
/// coloured frame (class `Opening`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gap {
    pub id: String,
    pub at: [f32; 2],
    #[serde(default = "default_door_width")]
    pub width: f32,
    /// Height of the lintel's underside; default: the world's `door_height`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height: Option<f32>,
}

/// An object: an ontology class over an oriented rectangular footprint
/// (`size: [w, d]`, `w` along the object's x axis after `yaw` degrees),
/// `height` metres tall. It stands on the floor, on the object named by `on`
/// (a cup on a table: its base is the table's top), or at `elevation` metres
/// (a painting on a wall). Only objects standing on the floor are obstacles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Object {
    pub id: String,
    pub class: String,
    pub at: [f32; 2],
    pub size: [f32; 2],
    pub height: f32,
    #[serde(default, skip_serializing_if = "is_zero")]
    pub yaw: f32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub on: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elevation: Option<f32>,
}

impl Object {
    /// The footprint as an oriented box.
    pub fn footprint(&self) -> Obb {
        Obb::new(
            Vec2::new(self.at[0], self.at[1]),
            Vec2::new(self.size[0] * 0.5, self.size[1] * 0.5),
            self.yaw.to_radians(),
        )
    }
}

/// The robot's start pose: position in metres, yaw in degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartPose {
    pub x: f32,
    pub y: f32,
    #[serde(default)]
    pub yaw: f32,
}

/// The robot: a disc of `radius` metres on a discrete lattice of `step`
/// metres, turning by `rotation_step` degrees (45 or 90); speeds set the
/// simulated time of each action.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    pub start: StartPose,
    #[serde(default = "default_radius")]
    pub radius: f32,
    #[serde(default = "default_step")]
    pub step: f32,
    #[serde(default = "default_rotation_step")]
    pub rotation_step: f32,
    /// Metres per second.
    #[serde(default = "default_linear_speed")]
    pub linear_speed: f32,
    /// Degrees per second.
    #[serde(default = "default_angular_speed")]
    pub angular_speed: f32,
}

impl RobotSpec {
    /// Default body and actuation at a start pose.
    pub fn new(start: StartPose) -> RobotSpec {
        RobotSpec {
            start,
            radius: default_radius(),
            step: default_step(),
            rotation_step: default_rotation_step(),
            linear_speed: default_linear_speed(),
            angular_speed: default_angular_speed(),
        }
    }
}

/// The ego camera: horizontal field of view (degrees), height above the floor
/// (metres), pitch (degrees, positive up) and image size in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    #[serde(default = "default_hfov")]
    pub hfov: f32,
    #[serde(default = "default_camera_height")]
    pub height: f32,
    #[serde(default = "default_pitch")]
    pub pitch: f32,
    #[serde(default = "default_image")]
    pub image: [u32; 2],
}

impl Default for CameraSpec {
    fn default() -> Self {
        CameraSpec {
            hfov: default_hfov(),
            height: default_camera_height(),
            pitch: default_pitch(),
            image: default_image(),
        }
    }
}

impl CameraSpec {
    /// Focal length in pixels (square pixels) for an image `width` wide.
    pub fn focal_px(&self, width: u32) -> f32 {
        (width as f32 * 0.5) / (self.hfov.to_radians() * 0.5).tan()
    }
    /// Vertical field of view in degrees, from the horizontal one and the
    /// image aspect ratio.
    pub fn vfov(&self) -> f32 {
        let [w, h] = self.image;
        let f = self.focal_px(w.max(1));
        2.0 * (h as f32 * 0.5 / f).atan().to_degrees()
    }
}

/// A simulated building and the task in it. See the module docs for the
/// file format.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct World {
    /// Defaults to the file stem (or the embedded name).
    #[serde(default)]
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The ontology class to find (`Cup`, `Orange`).
    pub target: String,
    #[serde(default = "default_success_distance")]
    pub success_distance: f32,
    #[serde(default = "default_max_steps")]
    pub max_steps: u32,
    #[serde(default = "default_wall_height")]
    pub wall_height: f32,
    #[serde(default = "default_door_height")]
    pub door_height: f32,
    pub robot: RobotSpec,
    #[serde(default)]
    pub camera: CameraSpec,
    #[serde(default)]
    pub rooms: Vec<Room>,
    #[serde(default)]
    pub walls: Vec<Wall>,
    #[serde(default)]
    pub doors: Vec<Gap>,
    #[serde(default)]
    pub openings: Vec<Gap>,
    #[serde(default)]
    pub objects: Vec<Object>,
    /// The simulated detector's noise in this world (`noise: { miss: 0.2,
    /// confusion: 0.1 }`, see `noise.rs`); none when absent. A suite's
    /// or the command line's noise replaces it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<crate::noise::Noise>,
    /// The base's actuation noise (`actuation: { slip: 0.05 }`, see
    /// `actuation.rs`); exact when absent. The command line's
    /// `--slip` / `--actuation` replaces it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuation: Option<crate::actuation::Actuation>,
    /// Classes that count as another for success ("a Mug is a Cup"): filled
    /// by the harness from the knowledge's class hierarchy, not from the file,
    /// so the simulator itself knows no ontology.
    #[serde(skip)]
    pub kinds: std::collections::BTreeMap<String, Vec<String>>,
    /// Where each item was defined, for error messages.
    #[serde(skip)]
    source: SourceMap,
}

/// The file label and the line of each list item, kept for messages.
#[derive(Debug, Clone, Default, PartialEq)]
struct SourceMap {
    file: String,
    robot: Option<u32>,
    camera: Option<u32>,
    noise: Option<u32>,
    actuation: Option<u32>,
    rooms: Vec<u32>,
    walls: Vec<u32>,
    doors: Vec<u32>,
    openings: Vec<u32>,
    objects: Vec<u32>,
}

/// The on-disk shape of [`World`], with the location of each item.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WorldFile {
    #[serde(default)]
    name: String,
    #[serde(default)]
    description: Option<String>,
    target: String,
    #[serde(default = "default_success_distance")]
    success_distance: f32,
    #[serde(default = "default_max_steps")]
    max_steps: u32,
    #[serde(default = "default_wall_height")]
    wall_height: f32,
    #[serde(default = "default_door_height")]
    door_height: f32,
    robot: Spanned<RobotSpec>,
    #[serde(default)]
    camera: Option<Spanned<CameraSpec>>,
    #[serde(default)]
    rooms: Vec<Spanned<Room>>,
    #[serde(default)]
    walls: Vec<Spanned<Wall>>,
    #[serde(default)]
    doors: Vec<Spanned<Gap>>,
    #[serde(default)]
    openings: Vec<Spanned<Gap>>,
    #[serde(default)]
    objects: Vec<Spanned<Object>>,
    #[serde(default)]
    noise: Option<Spanned<crate::noise::Noise>>,
    #[serde(default)]
    actuation: Option<Spanned<crate::actuation::Actuation>>,
}

fn line_of<T>(s: &Spanned<T>) -> u32 {
    s.referenced.line().min(u32::MAX as u64) as u32
}

fn split<T>(items: Vec<Spanned<T>>) -> (Vec<T>, Vec<u32>) {
    items
        .into_iter()
        .map(|s| (line_of(&s), s.value))
        .map(|(l, v)| (v, l))
        .unzip()
}

/// A world file could not be read, parsed or validated.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WorldError {
    #[error("{path}: cannot read world file: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// Not valid YAML, or not the schema (unknown field, wrong type, missing field).
    #[error("{file}:{line}:{column}: {message}")]
    Parse {
        file: String,
        line: u32,
        column: u32,
        message: String,
    },
    /// Valid YAML describing an impossible world.
    #[error("{file}:{line}: {field}: {problem}", line = DisplayLine(*.line))]
    Invalid {
        file: String,
        /// 0 when unknown (a world built in code).
        line: u32,
        /// The item and field, e.g. `objects[3] (chair-1).size`.
        field: String,
        problem: Problem,
    },
    #[error("no embedded world named {name:?} (known: {})", known.join(", "))]
    UnknownEmbedded { name: String, known: Vec<String> },
    #[error("cannot write world as YAML: {0}")]
    Serialize(#[source] serde_saphyr::SerializeError),
}

struct DisplayLine(u32);
impl fmt::Display for DisplayLine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0 == 0 {
            f.write_str("?")
        } else {
            write!(f, "{}", self.0)
        }
    }
}

impl WorldError {
    /// The 1-based line the error points at, when known.
    pub fn line(&self) -> Option<u32> {
        match self {
            WorldError::Parse { line, .. } | WorldError::Invalid { line, .. } if *line > 0 => {
                Some(*line)
            }
            _ => None,
        }
    }
}

/// What is wrong with a valid-YAML world.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Problem {
    #[error("{0} is not a finite number")]
    NotFinite(f32),
    #[error("must be positive, is {0}")]
    NotPositive(f32),
    #[error("{value} is out of range ({range})")]
    OutOfRange { value: f32, range: &'static str },
    #[error("duplicate id {0:?}")]
    DuplicateId(String),
    #[error("{0}")]
    BadShape(&'static str),
    #[error("inside {wall}")]
    ObjectInWall { wall: String },
    #[error(
        "does not lie on any wall (a gap must be centred on a wall segment and fit inside it)"
    )]
    GapOffWall,
    #[error("stands on {0:?}, which is not an object of this world")]
    MissingSupport(String),
    #[error("support chain loops back to itself")]
    SupportCycle,
    #[error("its centre is not over its support {0:?}")]
    NotOverSupport(String),
    #[error("robot starts in collision with {0}")]
    RobotInCollision(String),
    /// The start, or an object, is in no room of the world.
    #[error("({x}, {y}) is in no room: {what}")]
    OutsideEveryRoom { x: f32, y: f32, what: &'static str },
    /// Every instance of the target is out of the camera's sight.
    #[error("the target {class} can never be seen: {why}")]
    NeverVisible { class: String, why: String },
}

impl World {
    /// Parses and validates a world. `file` names the source in messages
    /// (a path, or `embedded:paper-cup`); it also gives the default name.
    pub fn from_yaml_str(src: &str, file: &str) -> Result<World, WorldError> {
        let raw: WorldFile = serde_saphyr::from_str(src).map_err(|e| {
            let (line, column) = e
                .location()
                .map(|l| (l.line() as u32, l.column() as u32))
                .unwrap_or((0, 0));
            WorldError::Parse {
                file: file.to_string(),
                line,
                column,
                message: first_line(&e.without_snippet().to_string()),
            }
        })?;
        let (rooms, room_lines) = split(raw.rooms);
        let (walls, wall_lines) = split(raw.walls);
        let (doors, door_lines) = split(raw.doors);
        let (openings, opening_lines) = split(raw.openings);
        let (objects, object_lines) = split(raw.objects);
        let robot_line = line_of(&raw.robot);
        let camera_line = raw.camera.as_ref().map(line_of);
        let noise_line = raw.noise.as_ref().map(line_of);
        let actuation_line = raw.actuation.as_ref().map(line_of);
        let name = if raw.name.is_empty() {
            default_name(file)
        } else {
            raw.name
        };
        let world = World {
            name,
            description: raw.description,
            target: raw.target,
            success_distance: raw.success_distance,
            max_steps: raw.max_steps,
            wall_height: raw.wall_height,
            door_height: raw.door_height,
            robot: raw.robot.value,
            camera: raw.camera.map(|c| c.value).unwrap_or_default(),
            rooms,
            walls,
            doors,
            openings,
            objects,
            noise: raw.noise.map(|n| n.value),
            actuation: raw.actuation.map(|a| a.value),
            kinds: Default::default(),
            source: SourceMap {
                file: file.to_string(),
                robot: Some(robot_line),
                camera: camera_line,
                noise: noise_line,
                actuation: actuation_line,
                rooms: room_lines,
                walls: wall_lines,
                doors: door_lines,
                openings: opening_lines,
                objects: object_lines,
            },
        };
        world.validate()?;
        Ok(world)
    }

    /// An empty world (no walls, rooms or objects) with default settings,
    /// for worlds built in code (a generator); fill the public fields, then
    /// call [`World::validate`].
    pub fn new(name: &str, target: &str, start: StartPose) -> World {
        World {
            name: name.to_string(),
            description: None,
            target: target.to_string(),
            success_distance: default_success_distance(),
            max_steps: default_max_steps(),
            wall_height: default_wall_height(),
            door_height: default_door_height(),
            robot: RobotSpec::new(start),
            camera: CameraSpec::default(),
            rooms: Vec::new(),
            walls: Vec::new(),
            doors: Vec::new(),
            openings: Vec::new(),
            objects: Vec::new(),
            noise: None,
            actuation: None,
            kinds: Default::default(),
            source: SourceMap {
                file: format!("generated:{name}"),
                ..SourceMap::default()
            },
        }
    }

    /// Reads, parses and validates a world file.
    pub fn load(path: impl AsRef<Path>) -> Result<World, WorldError> {
        let path = path.as_ref();
        let label = path.display().to_string();
        let src = std::fs::read_to_string(path).map_err(|source| WorldError::Io {
            path: label.clone(),
            source,
        })?;
        World::from_yaml_str(&src, &label)
    }

    /// One of the worlds shipped in the binary (see [`World::embedded_names`]).
    pub fn embedded(name: &str) -> Result<World, WorldError> {
        match EMBEDDED.iter().find(|(n, _)| *n == name) {
            Some((n, src)) => World::from_yaml_str(src, &format!("worlds/{n}.yaml")),
            None => Err(WorldError::UnknownEmbedded {
                name: name.to_string(),
                known: World::embedded_names()
                    .iter()
                    .map(|s| s.to_string())
                    .collect(),
            }),
        }
    }

    /// The names of the embedded worlds.
    pub fn embedded_names() -> Vec<&'static str> {
        EMBEDDED.iter().map(|(n, _)| *n).collect()
    }

    /// An embedded world by name, or else a world file at that path.
    pub fn resolve(name_or_path: &str) -> Result<World, WorldError> {
        if EMBEDDED.iter().any(|(n, _)| *n == name_or_path) {
            World::embedded(name_or_path)
        } else {
            World::load(name_or_path)
        }
    }

    /// The world as YAML that [`World::from_yaml_str`] reads back.
    pub fn to_yaml(&self) -> Result<String, WorldError> {
        serde_saphyr::to_string(self).map_err(WorldError::Serialize)
    }

    /// Where this world came from (a path or `worlds/<name>.yaml`).
    pub fn source_file(&self) -> &str {
        &self.source.file
    }

    /// The robot's start position in metres and yaw in radians.
    pub fn start_pose(&self) -> (f32, f32, f32) {
        let s = self.robot.start;
        (s.x, s.y, s.yaw.to_radians())
    }

    /// The zone of the first room containing the point.
    pub fn zone_at(&self, x: f32, y: f32) -> Option<Zone> {
        self.rooms
            .iter()
            .find(|r| r.contains(Vec2::new(x, y)))
            .map(|r| r.zone)
    }

    /// Indices of the objects of a class.
    pub fn instances_of<'a>(&'a self, class: &'a str) -> impl Iterator<Item = usize> + 'a {
        self.objects
            .iter()
            .enumerate()
            .filter(move |(_, o)| self.counts_as(&o.class, class))
            .map(|(i, _)| i)
    }

    /// Whether an object of class `class` counts as a `target` (the same
    /// class, or one of `kinds[target]`).
    pub fn counts_as(&self, class: &str, target: &str) -> bool {
        class == target
            || self
                .kinds
                .get(target)
                .is_some_and(|k| k.iter().any(|c| c == class))
    }

    /// The height of an object's base above the floor: its support's top
    /// (recursively), its `elevation`, or 0. `None` for a support cycle or a
    /// missing support.
    pub fn base_height(&self, index: usize) -> Option<f32> {
        let ids: HashMap<&str, usize> = self
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| (o.id.as_str(), i))
            .collect();
        let mut z = 0.0;
        let mut cur = self.objects.get(index)?;
        for _ in 0..=self.objects.len() {
            if let Some(e) = cur.elevation {
                return Some(z + e);
            }
            match &cur.on {
                None => return Some(z),
                Some(s) => {
                    let sup = &self.objects[*ids.get(s.as_str())?];
                    z += sup.height;
                    cur = sup;
                }
            }
        }
        None
    }

    /// Whether an object stands on the floor (and is an obstacle).
    pub fn is_floor_object(&self, index: usize) -> bool {
        self.objects
            .get(index)
            .is_some_and(|o| o.on.is_none() && o.elevation.is_none_or(|e| e <= 0.0))
    }

    /// The axis-aligned bounds of walls, rooms and objects: `(min, max)`.
    pub fn bounds(&self) -> (Vec2, Vec2) {
        let mut lo = Vec2::new(f32::INFINITY, f32::INFINITY);
        let mut hi = Vec2::new(f32::NEG_INFINITY, f32::NEG_INFINITY);
        let mut add = |p: Vec2, pad: f32| {
            lo = lo.min(p - Vec2::splat(pad));
            hi = hi.max(p + Vec2::splat(pad));
        };
        for w in &self.walls {
            for (a, b) in w.segments() {
                add(a, w.thickness);
                add(b, w.thickness);
            }
        }
        for r in &self.rooms {
            for p in r.outline() {
                add(p, 0.0);
            }
        }
        for o in &self.objects {
            for p in o.footprint().corners() {
                add(p, 0.0);
            }
        }
        let s = self.robot.start;
        add(Vec2::new(s.x, s.y), self.robot.radius);
        (lo, hi)
    }

    fn invalid(&self, line: Option<u32>, field: String, problem: Problem) -> WorldError {
        WorldError::Invalid {
            file: self.source.file.clone(),
            line: line.unwrap_or(0),
            field,
            problem,
        }
    }

    /// Checks numbers, ids, references and geometry
    /// ([`World::validate_structure`]), then that the task is possible
    /// ([`World::validate_task`]). Called by the loaders; call it again
    /// after building or editing a world in code.
    pub fn validate(&self) -> Result<(), WorldError> {
        self.validate_structure()?;
        self.validate_task()
    }

    /// That the robot can do what the world asks: it starts inside a room,
    /// every object is in a room (worlds with no rooms skip both), and some
    /// instance of the target is where the camera can see it from within
    /// the success distance (see `reach.rs`).
    pub fn validate_task(&self) -> Result<(), WorldError> {
        let src = &self.source;
        if !self.rooms.is_empty() {
            let s = self.robot.start;
            if !crate::reach::in_some_room(self, Vec2::new(s.x, s.y), 0.0) {
                return Err(self.invalid(
                    src.robot,
                    "robot.start".into(),
                    Problem::OutsideEveryRoom {
                        x: s.x,
                        y: s.y,
                        what: "the robot must start on the floor of a room",
                    },
                ));
            }
            for (i, o) in self.objects.iter().enumerate() {
                // A painting's centre may sit in the wall between rooms.
                let slack = 0.5 * o.size[0].max(o.size[1]) + 0.1;
                if !crate::reach::in_some_room(self, Vec2::new(o.at[0], o.at[1]), slack) {
                    return Err(self.invalid(
                        src.objects.get(i).copied(),
                        format!("objects[{i}] ({}).at", o.id),
                        Problem::OutsideEveryRoom {
                            x: o.at[0],
                            y: o.at[1],
                            what: "an object must be in a room",
                        },
                    ));
                }
            }
        }
        let targets: Vec<usize> = self
            .objects
            .iter()
            .enumerate()
            .filter(|(_, o)| o.class == self.target)
            .map(|(i, _)| i)
            .collect();
        let mut first = None;
        for &i in &targets {
            match crate::reach::never_visible(self, i) {
                None => return Ok(()),
                Some(why) => {
                    first.get_or_insert((i, why));
                }
            }
        }
        match first {
            Some((i, why)) => Err(self.invalid(
                src.objects.get(i).copied(),
                format!("objects[{i}] ({})", self.objects[i].id),
                Problem::NeverVisible {
                    class: self.target.clone(),
                    why,
                },
            )),
            None => Ok(()),
        }
    }

    /// Checks numbers, ids, references and geometry. The robot-in-collision
    /// check lives in [`crate::Sim::new`], which owns the colliders, and is
    /// also run here.
    pub fn validate_structure(&self) -> Result<(), WorldError> {
        let src = &self.source;
        let line = |v: &Vec<u32>, i: usize| v.get(i).copied();

        // Task, robot, camera numbers.
        let top = |f: &str| f.to_string();
        positive(self.success_distance)
            .map_err(|p| self.invalid(None, top("success_distance"), p))?;
        positive(self.wall_height).map_err(|p| self.invalid(None, top("wall_height"), p))?;
        positive(self.door_height).map_err(|p| self.invalid(None, top("door_height"), p))?;
        if self.max_steps == 0 {
            return Err(self.invalid(None, top("max_steps"), Problem::NotPositive(0.0)));
        }
        if let Some(n) = &self.noise {
            if let Err(crate::noise::NoiseError::OutOfRange { key, value, .. }) = n.validate() {
                let range = if key == "miss_frames" {
                    "1..=1e6"
                } else {
                    "0..=1"
                };
                return Err(self.invalid(
                    src.noise,
                    format!("noise.{key}"),
                    Problem::OutOfRange { value, range },
                ));
            }
        }
        if let Some(a) = &self.actuation {
            if let Err(crate::actuation::ActuationError::OutOfRange { key, value, range }) =
                a.validate()
            {
                return Err(self.invalid(
                    src.actuation,
                    format!("actuation.{key}"),
                    Problem::OutOfRange { value, range },
                ));
            }
        }
        let r = &self.robot;
        let rl = src.robot;
        finite(r.start.x).map_err(|p| self.invalid(rl, top("robot.start.x"), p))?;
        finite(r.start.y).map_err(|p| self.invalid(rl, top("robot.start.y"), p))?;
        finite(r.start.yaw).map_err(|p| self.invalid(rl, top("robot.start.yaw"), p))?;
        positive(r.radius).map_err(|p| self.invalid(rl, top("robot.radius"), p))?;
        positive(r.step).map_err(|p| self.invalid(rl, top("robot.step"), p))?;
        positive(r.linear_speed).map_err(|p| self.invalid(rl, top("robot.linear_speed"), p))?;
        positive(r.angular_speed).map_err(|p| self.invalid(rl, top("robot.angular_speed"), p))?;
        if r.rotation_step != 45.0 && r.rotation_step != 90.0 {
            return Err(self.invalid(
                rl,
                top("robot.rotation_step"),
                Problem::OutOfRange {
                    value: r.rotation_step,
                    range: "45 or 90 degrees",
                },
            ));
        }
        let c = &self.camera;
        let cl = src.camera;
        if !(c.hfov.is_finite() && c.hfov > 1.0 && c.hfov < 179.0) {
            return Err(self.invalid(
                cl,
                top("camera.hfov"),
                Problem::OutOfRange {
                    value: c.hfov,
                    range: "1..179 degrees",
                },
            ));
        }
        positive(c.height).map_err(|p| self.invalid(cl, top("camera.height"), p))?;
        if !(c.pitch.is_finite() && c.pitch.abs() < 60.0) {
            return Err(self.invalid(
                cl,
                top("camera.pitch"),
                Problem::OutOfRange {
                    value: c.pitch,
                    range: "-60..60 degrees",
                },
            ));
        }
        for (k, v) in c.image.iter().enumerate() {
            if !(8..=4096).contains(v) {
                return Err(self.invalid(
                    cl,
                    format!("camera.image[{k}]"),
                    Problem::OutOfRange {
                        value: *v as f32,
                        range: "8..4096 pixels",
                    },
                ));
            }
        }

        // Ids are unique per list (objects and gaps are referred to by id).
        let mut seen = HashSet::new();
        for (i, o) in self.objects.iter().enumerate() {
            if !seen.insert(o.id.as_str()) {
                return Err(self.invalid(
                    line(&src.objects, i),
                    format!("objects[{i}] ({}).id", o.id),
                    Problem::DuplicateId(o.id.clone()),
                ));
            }
        }

        for (i, room) in self.rooms.iter().enumerate() {
            let f = |s: &str| format!("rooms[{i}] ({}){s}", room.id);
            let l = line(&src.rooms, i);
            match (&room.rect, &room.polygon) {
                (Some(rect), None) => {
                    for v in rect {
                        finite(*v).map_err(|p| self.invalid(l, f(".rect"), p))?;
                    }
                    if rect[2] == rect[0] || rect[3] == rect[1] {
                        return Err(self.invalid(
                            l,
                            f(".rect"),
                            Problem::BadShape("a rect needs a non-zero width and depth"),
                        ));
                    }
                }
                (None, Some(poly)) => {
                    if poly.len() < 3 {
                        return Err(self.invalid(
                            l,
                            f(".polygon"),
                            Problem::BadShape("a polygon needs at least 3 points"),
                        ));
                    }
                    for v in poly.iter().flatten() {
                        finite(*v).map_err(|p| self.invalid(l, f(".polygon"), p))?;
                    }
                    let outline = room.outline();
                    if crate::geometry::polygon_area(&outline).abs() < 1e-4 {
                        return Err(self.invalid(
                            l,
                            f(".polygon"),
                            Problem::BadShape(
                                "the polygon encloses no area (its points are on one line, or its halves cancel)",
                            ),
                        ));
                    }
                    if crate::geometry::polygon_self_touches(&outline) {
                        return Err(self.invalid(
                            l,
                            f(".polygon"),
                            Problem::BadShape(
                                "the polygon touches or crosses itself (a repeated point, a figure eight)",
                            ),
                        ));
                    }
                }
                _ => {
                    return Err(self.invalid(
                        l,
                        f(""),
                        Problem::BadShape("give exactly one of `rect` or `polygon`"),
                    ))
                }
            }
        }

        for (i, wall) in self.walls.iter().enumerate() {
            let f = |s: &str| format!("walls[{i}] ({}){s}", wall.id);
            let l = line(&src.walls, i);
            positive(wall.thickness).map_err(|p| self.invalid(l, f(".thickness"), p))?;
            match (&wall.from, &wall.to, &wall.points) {
                (Some(a), Some(b), None) => {
                    for v in a.iter().chain(b) {
                        finite(*v).map_err(|p| self.invalid(l, f(".from"), p))?;
                    }
                }
                (None, None, Some(pts)) => {
                    if pts.len() < 2 {
                        return Err(self.invalid(
                            l,
                            f(".points"),
                            Problem::BadShape("a wall polyline needs at least 2 points"),
                        ));
                    }
                    for v in pts.iter().flatten() {
                        finite(*v).map_err(|p| self.invalid(l, f(".points"), p))?;
                    }
                }
                _ => {
                    return Err(self.invalid(
                        l,
                        f(""),
                        Problem::BadShape("give either `from` and `to`, or `points`"),
                    ))
                }
            }
            if wall
                .segments()
                .iter()
                .any(|(a, b)| (*a - *b).length() < 1e-4)
            {
                return Err(self.invalid(
                    l,
                    f(""),
                    Problem::BadShape("a wall segment has zero length"),
                ));
            }
        }

        for (list, name, lines) in [
            (&self.doors, "doors", &src.doors),
            (&self.openings, "openings", &src.openings),
        ] {
            for (i, g) in list.iter().enumerate() {
                let f = |s: &str| format!("{name}[{i}] ({}){s}", g.id);
                let l = line(lines, i);
                finite(g.at[0])
                    .and(finite(g.at[1]))
                    .map_err(|p| self.invalid(l, f(".at"), p))?;
                positive(g.width).map_err(|p| self.invalid(l, f(".width"), p))?;
                if let Some(h) = g.height {
                    positive(h).map_err(|p| self.invalid(l, f(".height"), p))?;
                }
                if crate::scene::wall_of_gap(self, g).is_none() {
                    return Err(self.invalid(l, f(".at"), Problem::GapOffWall));
                }
            }
        }

        let ids: HashMap<&str, usize> = self
            .objects
            .iter()
            .enumerate()
            .map(|(i, o)| (o.id.as_str(), i))
            .collect();
        for (i, o) in self.objects.iter().enumerate() {
            let f = |s: &str| format!("objects[{i}] ({}){s}", o.id);
            let l = line(&src.objects, i);
            if o.class.trim().is_empty() {
                return Err(self.invalid(l, f(".class"), Problem::BadShape("empty class")));
            }
            finite(o.at[0])
                .and(finite(o.at[1]))
                .map_err(|p| self.invalid(l, f(".at"), p))?;
            positive(o.size[0])
                .and(positive(o.size[1]))
                .map_err(|p| self.invalid(l, f(".size"), p))?;
            positive(o.height).map_err(|p| self.invalid(l, f(".height"), p))?;
            finite(o.yaw).map_err(|p| self.invalid(l, f(".yaw"), p))?;
            if let Some(e) = o.elevation {
                if !(e.is_finite() && e >= 0.0) {
                    return Err(self.invalid(
                        l,
                        f(".elevation"),
                        Problem::OutOfRange {
                            value: e,
                            range: ">= 0 metres",
                        },
                    ));
                }
                if o.on.is_some() {
                    return Err(self.invalid(
                        l,
                        f(""),
                        Problem::BadShape("give at most one of `on` and `elevation`"),
                    ));
                }
            }
            if let Some(s) = &o.on {
                let Some(&j) = ids.get(s.as_str()) else {
                    return Err(self.invalid(l, f(".on"), Problem::MissingSupport(s.clone())));
                };
                if self.base_height(i).is_none() {
                    return Err(self.invalid(l, f(".on"), Problem::SupportCycle));
                }
                if !self.objects[j]
                    .footprint()
                    .contains(Vec2::new(o.at[0], o.at[1]))
                {
                    return Err(self.invalid(l, f(".at"), Problem::NotOverSupport(s.clone())));
                }
            }
        }

        // Geometry: floor objects must not cut into walls, the robot must start free.
        let scene = crate::scene::Scene::build(self);
        for (i, o) in self.objects.iter().enumerate() {
            if !self.is_floor_object(i) {
                continue;
            }
            let fp = o.footprint();
            if let Some(w) = scene.walls().find(|p| p.footprint.intersects(&fp)) {
                return Err(self.invalid(
                    line(&src.objects, i),
                    format!("objects[{i}] ({})", o.id),
                    Problem::ObjectInWall {
                        wall: w.label.clone(),
                    },
                ));
            }
        }
        let start = Vec2::new(r.start.x, r.start.y);
        if let Some(p) = scene
            .colliders()
            .find(|p| p.footprint.distance_to_point(start) < r.radius + crate::physics::SKIN)
        {
            return Err(self.invalid(
                rl,
                top("robot.start"),
                Problem::RobotInCollision(p.label.clone()),
            ));
        }
        Ok(())
    }
}

/// The parser's message without its snippet or its own " at line N, column M"
/// (the error already starts with `file:line:column`).
/// Where a YAML parse error is (1-based line and column, 0 when unknown)
/// and the first line of its message without the source snippet: what the
/// located `Parse` errors of worlds, placement models, palettes and bench
/// suites carry.
pub fn yaml_error_parts(e: &serde_saphyr::Error) -> (u32, u32, String) {
    let (line, column) = e
        .location()
        .map(|l| (l.line() as u32, l.column() as u32))
        .unwrap_or((0, 0));
    let message = e
        .without_snippet()
        .to_string()
        .lines()
        .next()
        .unwrap_or("")
        .to_string();
    (line, column, message)
}

fn first_line(s: &str) -> String {
    let line = s
        .lines()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("")
        .trim();
    match line.rfind(" at line ") {
        Some(k) if line[k..].contains("column") => line[..k].to_string(),
        _ => line.to_string(),
    }
}

fn default_name(file: &str) -> String {
    Path::new(file)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or(file)
        .to_string()
}

fn finite(v: f32) -> Result<(), Problem> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Problem::NotFinite(v))
    }
}

fn positive(v: f32) -> Result<(), Problem> {
    finite(v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(Problem::NotPositive(v))
    }
}

fn is_zero(v: &f32) -> bool {
    *v == 0.0
}
fn default_wall_thickness() -> f32 {
    0.1
}
fn default_door_width() -> f32 {
    1.0
}
fn default_radius() -> f32 {
    0.2
}
fn default_step() -> f32 {
    0.25
}
fn default_rotation_step() -> f32 {
    45.0
}
fn default_linear_speed() -> f32 {
    0.5
}
fn default_angular_speed() -> f32 {
    90.0
}
fn default_hfov() -> f32 {
    70.0
}
fn default_camera_height() -> f32 {
    0.8
}
/// Tilted down like a mobile base's camera: the floor shows from about
/// 0.6 m ahead instead of 1.5 m, which free space from the image needs.
fn default_pitch() -> f32 {
    -20.0
}
fn default_image() -> [u32; 2] {
    [320, 240]
}
fn default_success_distance() -> f32 {
    1.5
}
fn default_max_steps() -> u32 {
    500
}
fn default_wall_height() -> f32 {
    2.5
}
fn default_door_height() -> f32 {
    2.0
}

/// The embedded worlds: (name, YAML source).
const EMBEDDED: &[(&str, &str)] = &[
    ("paper-office", include_str!("../worlds/paper-office.yaml")),
    ("paper-cup", include_str!("../worlds/paper-cup.yaml")),
    ("house-1", include_str!("../worlds/house-1.yaml")),
    ("house-2", include_str!("../worlds/house-2.yaml")),
    ("house-3", include_str!("../worlds/house-3.yaml")),
];
