//! The simulator: one world, one robot. It executes discrete actions with
//! collision, renders the ego view, and answers ground-truth questions the
//! robot itself must never see (is this a success pose, how far is the
//! target, the occupancy grid for geodesic SPL).

use crate::actuation::{Actuation, StepDraw};
use crate::detector::{ColourKeyDetector, ColourKeyOptions};
use crate::freespace::FloorFreeSpace;
use crate::geometry::Vec2;
use crate::palette::{Palette, Rgb};
use crate::physics::{Lattice, Physics};
use crate::render::{piece_colours, Frame, Renderer};
use crate::scene::{PieceKind, Scene};
use crate::surface::Surfaces;
use crate::topdown::{top_down, Overlay};
use crate::world::{World, WorldError};
use geosem_engine::{Action, Outcome, Pose, RgbImage};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;

/// Why a simulator could not be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    #[error(transparent)]
    World(#[from] WorldError),
    #[error("{file}: object {object} has class {class:?}, which has no colour in the palette")]
    UnknownClass {
        file: String,
        object: String,
        class: String,
    },
}

/// A pose that counts as found ([`Sim::nearest_success_pose`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SuccessPose {
    /// Lattice cell from the start and heading index.
    pub pose: Pose,
    /// The lattice path to it, metres.
    pub distance: f64,
}

/// A running simulation. Cheap queries, no interior mutability; `execute`
/// is the only way the robot moves.
pub struct Sim {
    world: World,
    palette: Palette,
    scene: Scene,
    colours: Vec<Rgb>,
    physics: Physics,
    renderer: Renderer,
    /// Textures and lighting of the ego view ([`Sim::set_textured`]); flat when `None`.
    surfaces: Option<Surfaces>,
    start: (f32, f32, f32),
    lattice: Lattice,
    seed: u64,
    time: f64,
    path_length: f64,
    steps: u32,
    trajectory: Vec<(f32, f32)>,
    /// The world's actuation noise; exact when `None` (then nothing below
    /// is used and the robot is always on its lattice).
    actuation: Option<Actuation>,
    rng: ChaCha8Rng,
    /// The real pose (position, yaw) once actuation noise moved it off the
    /// lattice, which then holds the commanded pose.
    actual: Option<(Vec2, f32)>,
}

/// Seed offset of the actuation draws, so they are not the detector's.
const ACTUATION_STREAM: u64 = 0x6163_7475_6174_6521;

impl Sim {
    /// A simulator over a validated world with the default palette.
    pub fn new(world: &World, seed: u64) -> Result<Sim, SimError> {
        Sim::with_palette(world, Palette::default(), seed)
    }

    /// A simulator with another palette (all object classes need a colour).
    pub fn with_palette(world: &World, palette: Palette, seed: u64) -> Result<Sim, SimError> {
        world.validate()?;
        let scene = Scene::build(world);
        let colours = piece_colours(&scene, world, &palette).map_err(|class| {
            let object = world
                .objects
                .iter()
                .find(|o| o.class == class)
                .map(|o| o.id.clone())
                .unwrap_or_else(|| class.clone());
            SimError::UnknownClass {
                file: world.source_file().to_string(),
                object,
                class,
            }
        })?;
        let physics = Physics::new(&scene, world.robot.radius);
        let start = world.start_pose();
        Ok(Sim {
            renderer: Renderer::new(&world.camera),
            surfaces: None,
            lattice: Lattice::new(world.robot.rotation_step),
            world: world.clone(),
            palette,
            scene,
            colours,
            physics,
            start,
            seed,
            time: 0.0,
            path_length: 0.0,
            steps: 0,
            trajectory: vec![(start.0, start.1)],
            actuation: world.actuation.filter(Actuation::is_noisy),
            rng: ChaCha8Rng::seed_from_u64(seed ^ ACTUATION_STREAM),
            actual: None,
        })
    }

    /// The actuation noise in effect (exact: `None`).
    pub fn actuation(&self) -> Option<&Actuation> {
        self.actuation.as_ref()
    }

    pub fn world(&self) -> &World {
        &self.world
    }
    pub fn palette(&self) -> &Palette {
        &self.palette
    }
    pub fn scene(&self) -> &Scene {
        &self.scene
    }
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The ego view from the current pose.
    pub fn render(&self) -> RgbImage {
        self.render_frame().image
    }

    /// The ego view with the owner of each pixel (textured when
    /// [`Sim::set_textured`] is on).
    pub fn render_frame(&self) -> Frame {
        self.renderer.render(
            &self.scene,
            &self.colours,
            &self.palette,
            self.pose(),
            self.surfaces.as_ref(),
        )
    }

    /// Textured, lit floors and walls in the ego view (the world's floor
    /// material, `surface.rs`), or flat ones (the default). Objects
    /// keep their exact class colours either way, so the colour-key
    /// detector's boxes do not change; the palette-colour floor estimator
    /// ([`Sim::free_space_estimator`]) needs flat floors, the ground truth
    /// ([`Sim::floor_truth`]) does not.
    pub fn set_textured(&mut self, on: bool) {
        self.surfaces = on.then(|| Surfaces::for_world(&self.world.name, &self.palette));
    }

    /// Whether the ego view is textured.
    pub fn textured(&self) -> bool {
        self.surfaces.is_some()
    }

    /// The renderer (camera model, horizon, ground-truth floor rows).
    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }

    /// Ground-truth free floor per image column of `frame` (one of this
    /// simulator's renders), metres along the column's bearing: the floor
    /// boundary from the owner buffer ([`Renderer::floor_rows`]), not from
    /// colours, through the same ground-plane geometry as
    /// [`FloorFreeSpace`]. On a flat render it equals
    /// [`FloorFreeSpace::column_distances`].
    pub fn floor_truth(&self, frame: &Frame) -> Vec<f32> {
        let h = frame.image.height();
        let rows = self.renderer.floor_rows(frame);
        FloorFreeSpace::new(self.world.camera, self.palette.floor).distances_of_rows(&rows, h)
    }

    /// Whether the next [`Sim::execute`] draws a stall (see
    /// `actuation.rs`), without drawing it: the draw is made again,
    /// the same, when the step is executed. For a base that must stand
    /// still while a stalled step is commanded (the ROS sim bridge), before
    /// the step ends as blocked.
    pub fn next_step_stalls(&self) -> bool {
        match self.actuation {
            Some(a) if a.stall > 0.0 => StepDraw::draw(&a, &mut self.rng.clone()).stalled,
            _ => false,
        }
    }

    /// Carries out one action. Translations that would collide anywhere
    /// along the way do not happen and return [`Outcome::Blocked`] (no time
    /// passes); rotations always succeed; a stop does nothing.
    pub fn execute(&mut self, action: Action) -> Outcome {
        self.steps += 1;
        if let Some(a) = self.actuation {
            return self.execute_noisy(action, a);
        }
        let r = &self.world.robot;
        match action {
            Action::Forward | Action::Backward => {
                let k = if action == Action::Forward { 1 } else { -1 };
                let next = self.lattice.moved(k);
                let from = self.position();
                let to = next.position(self.start, r.step);
                if self.physics.sweep(from, to).is_some() {
                    return Outcome::Blocked;
                }
                let d = (to - from).length() as f64;
                self.lattice = next;
                self.time += d / r.linear_speed as f64;
                self.path_length += d;
                self.trajectory.push((to.x, to.y));
                Outcome::Moved
            }
            Action::RotateLeft | Action::RotateRight => {
                let k = if action == Action::RotateLeft { 1 } else { -1 };
                self.lattice = self.lattice.turned(k);
                self.time += (r.rotation_step / r.angular_speed) as f64;
                Outcome::Moved
            }
            Action::Stop(_) => Outcome::Moved,
        }
    }

    /// One action with actuation noise (see [`crate::actuation`]): closed
    /// loop, the step ends on the odometry, so only the odometry's error
    /// moves the robot off the commanded pose and a stall is a blocked
    /// step; open loop, the step is timed and every error stays. A
    /// translation that would touch a collider does not happen (blocked,
    /// as without noise); a blocked step leaves the commanded pose alone.
    fn execute_noisy(&mut self, action: Action, a: Actuation) -> Outcome {
        let d = StepDraw::draw(&a, &mut self.rng);
        let r = &self.world.robot;
        let (from, yaw) = self.actual_pose();
        match action {
            Action::Forward | Action::Backward => {
                let k = if action == Action::Forward { 1.0 } else { -1.0 };
                let next = self.lattice.moved(k as i32);
                let commanded = (next.position(self.start, r.step)
                    - self.lattice.position(self.start, r.step))
                .length();
                let nominal = (commanded / r.linear_speed) as f64;
                let (length, turn) = if a.open_loop {
                    let moved = if d.stalled {
                        0.0
                    } else {
                        commanded * (1.0 - d.slip) * (1.0 + d.distance).max(0.0)
                    };
                    (moved, if d.stalled { 0.0 } else { d.angle })
                } else if d.stalled {
                    // No progress within the timeout: blocked.
                    self.time += 2.0 * nominal;
                    return Outcome::Blocked;
                } else {
                    ((commanded * (1.0 + d.odometry)).max(0.0), 0.0)
                };
                let to = from + Vec2::new(yaw.cos(), yaw.sin()) * (k * length);
                if self.physics.sweep(from, to).is_some() {
                    return Outcome::Blocked;
                }
                self.lattice = next;
                self.actual = Some((to, yaw + turn));
                // Closed loop drives on until the distance is measured:
                // slip costs time.
                self.time += if a.open_loop {
                    nominal
                } else {
                    nominal / (1.0 - d.slip as f64).max(0.5)
                };
                self.path_length += length as f64;
                self.trajectory.push((to.x, to.y));
                Outcome::Moved
            }
            Action::RotateLeft | Action::RotateRight => {
                let k = if action == Action::RotateLeft {
                    1.0
                } else {
                    -1.0
                };
                let step = r.rotation_step.to_radians();
                let nominal = (r.rotation_step / r.angular_speed) as f64;
                let turned = if a.open_loop {
                    if d.stalled {
                        0.0
                    } else {
                        k * step * (1.0 - d.slip) + d.angle
                    }
                } else if d.stalled {
                    self.time += 2.0 * nominal;
                    return Outcome::Blocked;
                } else {
                    k * step * (1.0 + d.odometry)
                };
                self.lattice = self.lattice.turned(k as i32);
                self.actual = Some((from, yaw + turned));
                self.time += if a.open_loop {
                    nominal
                } else {
                    nominal / (1.0 - d.slip as f64).max(0.5)
                };
                Outcome::Moved
            }
            Action::Stop(_) => Outcome::Moved,
        }
    }

    /// The real position and yaw (the lattice's while no noise moved it).
    fn actual_pose(&self) -> (Vec2, f32) {
        self.actual.unwrap_or_else(|| {
            (
                self.lattice.position(self.start, self.world.robot.step),
                self.start.2 + self.lattice.heading_angle(),
            )
        })
    }

    fn position(&self) -> Vec2 {
        self.actual_pose().0
    }

    /// Pose in world metres and radians (yaw counter-clockwise from +x):
    /// the real pose, which actuation noise may move off the lattice.
    pub fn pose(&self) -> (f32, f32, f32) {
        let (p, yaw) = self.actual_pose();
        (p.x, p.y, yaw.rem_euclid(std::f32::consts::TAU))
    }

    /// What the odometry measures, in world metres and radians: the
    /// commanded pose when each step is closed on it (the base drove until
    /// it read the step), the real pose in open loop (a timed base's
    /// odometry still sees where it went; nothing in the episode reads it).
    /// Without actuation noise, the pose.
    pub fn odometry_pose(&self) -> (f32, f32, f32) {
        match self.actuation {
            Some(a) if !a.open_loop => self.lattice_to_world(self.lattice_pose()),
            _ => self.pose(),
        }
    }

    /// The pose on the engine's lattice (cells of the step from the start,
    /// heading index), which the engine mirrors by dead reckoning.
    pub fn lattice_pose(&self) -> Pose {
        Pose {
            x: self.lattice.i,
            y: self.lattice.j,
            heading: self.lattice.heading,
        }
    }

    /// Heading in units of the rotation step from the start heading.
    pub fn heading_index(&self) -> u8 {
        self.lattice.heading
    }

    /// Simulated seconds of motion so far.
    pub fn sim_time(&self) -> f64 {
        self.time
    }

    /// Metres travelled so far.
    pub fn path_length(&self) -> f64 {
        self.path_length
    }

    /// Actions executed so far (blocked ones and stops included).
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// Positions visited, starting with the start.
    pub fn trajectory(&self) -> &[(f32, f32)] {
        &self.trajectory
    }

    /// Distance from the robot's centre to the nearest collider surface;
    /// below the robot radius means overlap (never happens).
    pub fn clearance(&self) -> f32 {
        self.physics.clearance(self.position())
    }

    /// Whether the robot could stand at a point.
    pub fn is_free(&self, x: f32, y: f32) -> bool {
        self.physics.collision_at(Vec2::new(x, y)).is_none()
    }

    /// Euclidean distance to the nearest instance of the class.
    pub fn distance_to_target(&self, class: &str) -> Option<f32> {
        let p = self.position();
        self.world
            .instances_of(class)
            .map(|i| {
                (Vec2::new(self.world.objects[i].at[0], self.world.objects[i].at[1]) - p).length()
            })
            .min_by(f32::total_cmp)
    }

    /// Indices (into [`World::objects`]) of the instances of a class visible
    /// in the current ego view, with their pixel counts.
    pub fn visible_instances(&self, class: &str) -> Vec<(usize, u32)> {
        let frame = self.render_frame_at(self.pose());
        let counts = frame.pixel_counts(self.scene.pieces.len());
        self.scene
            .pieces
            .iter()
            .zip(counts)
            .filter_map(|(p, n)| match p.kind {
                PieceKind::Object(i)
                    if n > 0 && self.world.counts_as(&self.world.objects[i].class, class) =>
                {
                    Some((i, n))
                }
                _ => None,
            })
            .collect()
    }

    /// The ego view from any pose `(x, y, yaw radians)` (for scoring and
    /// tests), always flat: the owners are what scoring reads.
    pub fn render_frame_at(&self, pose: (f32, f32, f32)) -> Frame {
        self.renderer
            .render(&self.scene, &self.colours, &self.palette, pose, None)
    }

    /// [`Sim::is_success_pose`] evaluated at any pose.
    pub fn is_success_at(&self, pose: (f32, f32, f32), class: &str) -> bool {
        let p = Vec2::new(pose.0, pose.1);
        let near = |i: usize| {
            let o = &self.world.objects[i];
            (Vec2::new(o.at[0], o.at[1]) - p).length() <= self.world.success_distance
        };
        if !self.world.instances_of(class).any(near) {
            return false;
        }
        let counts = self
            .render_frame_at(pose)
            .pixel_counts(self.scene.pieces.len());
        self.scene.pieces.iter().zip(counts).any(|(piece, n)| {
            matches!(piece.kind, PieceKind::Object(i)
                if n >= MIN_VISIBLE_PIXELS && self.world.counts_as(&self.world.objects[i].class, class) && near(i))
        })
    }

    /// Shortest path length (metres) over the robot's own lattice from the
    /// current cell to every reachable cell: cardinal moves of one step and,
    /// with 45 degree rotations, diagonal moves of `step * sqrt 2`, each
    /// checked with the same collision sweep as [`Sim::execute`]. Explores at
    /// most `max_cells` cells. Keys are lattice cells `(i, j)` from the start.
    pub fn lattice_distances(&self, max_cells: usize) -> HashMap<(i32, i32), f64> {
        use std::cmp::Reverse;
        use std::collections::BinaryHeap;
        let step = self.world.robot.step as f64;
        let headings = self.lattice.headings;
        let mut dist: HashMap<(i32, i32), f64> = HashMap::new();
        let mut heap = BinaryHeap::new();
        let start = (self.lattice.i, self.lattice.j);
        // Costs in micrometres keep the heap ordering total.
        let to_key = |d: f64| (d * 1e6).round() as u64;
        dist.insert(start, 0.0);
        heap.push(Reverse((0u64, start)));
        let mut done = std::collections::HashSet::new();
        while let Some(Reverse((c, cell))) = heap.pop() {
            if !done.insert(cell) || done.len() > max_cells {
                continue;
            }
            let here = Lattice {
                i: cell.0,
                j: cell.1,
                heading: 0,
                headings,
            };
            let from = here.position(self.start, self.world.robot.step);
            for h in 0..headings {
                let l = Lattice { heading: h, ..here }.moved(1);
                let next = (l.i, l.j);
                let to = l.position(self.start, self.world.robot.step);
                let diagonal = l.i != cell.0 && l.j != cell.1;
                let d = c as f64 / 1e6
                    + if diagonal {
                        step * std::f64::consts::SQRT_2
                    } else {
                        step
                    };
                if dist.get(&next).is_some_and(|&old| old <= d) {
                    continue;
                }
                if self.physics.sweep(from, to).is_some() {
                    continue;
                }
                dist.insert(next, d);
                heap.push(Reverse((to_key(d), next)));
            }
        }
        dist.retain(|k, _| done.contains(k));
        dist
    }

    /// The shortest lattice path (metres) from the current pose to a pose
    /// that counts as found ([`Sim::is_success_at`] at some heading), the
    /// `shortest` of SPL in the robot's own action space; `None` when no
    /// reachable pose is a success pose.
    pub fn shortest_success_path(&self, class: &str) -> Option<f64> {
        self.nearest_success_pose(&self.lattice_distances(200_000), class)
            .map(|s| s.distance)
    }

    /// The nearest lattice pose (cell and heading, from the start) that
    /// counts as found, over `dist` ([`Sim::lattice_distances`] from the
    /// current cell), with its distance: nearest cell first (ties by cell),
    /// then the first heading from which the target shows.
    pub fn nearest_success_pose(
        &self,
        dist: &HashMap<(i32, i32), f64>,
        class: &str,
    ) -> Option<SuccessPose> {
        let targets: Vec<Vec2> = self
            .world
            .instances_of(class)
            .map(|i| Vec2::new(self.world.objects[i].at[0], self.world.objects[i].at[1]))
            .collect();
        let mut cells: Vec<(&(i32, i32), &f64)> = dist.iter().collect();
        cells.sort_by(|a, b| a.1.total_cmp(b.1).then(a.0.cmp(b.0)));
        let step = self.world.robot.step;
        for (&(i, j), &d) in cells {
            let l = Lattice {
                i,
                j,
                heading: 0,
                headings: self.lattice.headings,
            };
            let p = l.position(self.start, step);
            if !targets
                .iter()
                .any(|t| (*t - p).length() <= self.world.success_distance)
            {
                continue;
            }
            for h in 0..self.lattice.headings {
                let yaw = self.start.2 + Lattice { heading: h, ..l }.heading_angle();
                if self.is_success_at((p.x, p.y, yaw), class) {
                    return Some(SuccessPose {
                        pose: Pose {
                            x: i,
                            y: j,
                            heading: h,
                        },
                        distance: d,
                    });
                }
            }
        }
        None
    }

    /// Ground truth of success: an instance of the class is within the
    /// success distance and shows at least `MIN_VISIBLE_PIXELS` pixels in the
    /// ego view (the renderer's owner buffer, not the detector). Any instance
    /// counts, not only the nearest: a hidden cup next to a visible one
    /// should not fail the episode.
    pub fn is_success_pose(&self, class: &str) -> bool {
        self.is_success_at(self.pose(), class)
    }

    /// The colour-key detector for this world's palette.
    pub fn detector(&self, options: ColourKeyOptions) -> ColourKeyDetector {
        ColourKeyDetector::new(self.palette.clone(), options)
    }

    /// The floor free-space estimator for this world's camera and floor colour.
    pub fn free_space_estimator(&self) -> FloorFreeSpace {
        FloorFreeSpace::new(self.world.camera, self.palette.floor)
    }

    /// A top-down picture with this episode's trajectory, start and current
    /// pose, and the given landmarks `(x, y, score in 0..1)`.
    pub fn top_down(&self, landmarks: &[(f32, f32, f32)], px_per_m: f32) -> RgbImage {
        top_down(
            &self.world,
            &self.scene,
            &self.palette,
            &self.overlay(landmarks),
            px_per_m,
        )
    }

    /// What [`Sim::top_down`] draws over the world (no target marked): a
    /// start for pictures that add their own marks.
    pub fn overlay(&self, landmarks: &[(f32, f32, f32)]) -> Overlay {
        Overlay {
            trajectory: self.trajectory.clone(),
            start: Some(self.start),
            end: Some(self.pose()),
            landmarks: landmarks.to_vec(),
            target: None,
        }
    }

    /// Converts a lattice pose of the engine (cells from the start) to world
    /// metres and radians.
    pub fn lattice_to_world(&self, pose: Pose) -> (f32, f32, f32) {
        let l = Lattice {
            i: pose.x,
            j: pose.y,
            heading: pose.heading,
            headings: self.lattice.headings,
        };
        let p = l.position(self.start, self.world.robot.step);
        (
            p.x,
            p.y,
            (self.start.2 + l.heading_angle()).rem_euclid(std::f32::consts::TAU),
        )
    }

    /// Free (robot fits) and occupied cells at `resolution` metres over the
    /// world's bounds: occupied where the robot's disc (plus skin) would
    /// touch a collider, i.e. the obstacles dilated by the robot radius.
    pub fn occupancy_grid(&self, resolution: f32) -> Grid {
        let res = if resolution.is_finite() && resolution > 0.01 {
            resolution
        } else {
            0.05
        };
        let (lo, hi) = self.world.bounds();
        let width = (((hi.x - lo.x) / res).ceil() as usize).clamp(1, 4096);
        let height = (((hi.y - lo.y) / res).ceil() as usize).clamp(1, 4096);
        let mut occupied = vec![false; width * height];
        for j in 0..height {
            for i in 0..width {
                let c = Vec2::new(lo.x + (i as f32 + 0.5) * res, lo.y + (j as f32 + 0.5) * res);
                occupied[j * width + i] = self.physics.collision_at(c).is_some();
            }
        }
        Grid {
            origin: (lo.x, lo.y),
            resolution: res,
            width,
            height,
            occupied,
        }
    }
}

/// Pixels an instance needs in the ego view to count as visible.
pub const MIN_VISIBLE_PIXELS: u32 = 4;

/// An occupancy grid: cell `(i, j)` covers
/// `[origin.x + i*res, origin.x + (i+1)*res) x [...]`, row-major in `j`.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub origin: (f32, f32),
    pub resolution: f32,
    pub width: usize,
    pub height: usize,
    /// `true`: the robot's centre cannot be here.
    pub occupied: Vec<bool>,
}

impl Grid {
    /// The cell holding a point.
    pub fn cell_of(&self, x: f32, y: f32) -> Option<(usize, usize)> {
        let i = ((x - self.origin.0) / self.resolution).floor();
        let j = ((y - self.origin.1) / self.resolution).floor();
        (i >= 0.0 && j >= 0.0 && (i as usize) < self.width && (j as usize) < self.height)
            .then_some((i as usize, j as usize))
    }

    /// The centre of a cell in world metres.
    pub fn center_of(&self, i: usize, j: usize) -> (f32, f32) {
        (
            self.origin.0 + (i as f32 + 0.5) * self.resolution,
            self.origin.1 + (j as f32 + 0.5) * self.resolution,
        )
    }

    pub fn is_free(&self, i: usize, j: usize) -> bool {
        i < self.width && j < self.height && !self.occupied[j * self.width + i]
    }

    /// Geodesic distance in metres from a point to every cell over free
    /// cells (8-connected, diagonals cost `sqrt 2`); INFINITY where
    /// unreachable, and everywhere when the point is not in a free cell.
    pub fn geodesic_from(&self, x: f32, y: f32) -> Vec<f32> {
        use std::cmp::Reverse;
        use std::collections::BinaryHeap;
        let mut dist = vec![f32::INFINITY; self.width * self.height];
        let Some((si, sj)) = self.cell_of(x, y) else {
            return dist;
        };
        if !self.is_free(si, sj) {
            return dist;
        }
        // Integer costs (1/1000 of a cell) keep the heap ordering total.
        let mut cost = vec![u64::MAX; dist.len()];
        let mut heap = BinaryHeap::new();
        cost[sj * self.width + si] = 0;
        heap.push(Reverse((0u64, si, sj)));
        const STEPS: [(i64, i64, u64); 8] = [
            (1, 0, 1000),
            (-1, 0, 1000),
            (0, 1, 1000),
            (0, -1, 1000),
            (1, 1, 1414),
            (1, -1, 1414),
            (-1, 1, 1414),
            (-1, -1, 1414),
        ];
        while let Some(Reverse((c, i, j))) = heap.pop() {
            if c > cost[j * self.width + i] {
                continue;
            }
            for (di, dj, dc) in STEPS {
                let (ni, nj) = (i as i64 + di, j as i64 + dj);
                if ni < 0 || nj < 0 {
                    continue;
                }
                let (ni, nj) = (ni as usize, nj as usize);
                // No corner cutting between two occupied cells.
                if !self.is_free(ni, nj) || !self.is_free(ni, j) || !self.is_free(i, nj) {
                    continue;
                }
                let nc = c + dc;
                let k = nj * self.width + ni;
                if nc < cost[k] {
                    cost[k] = nc;
                    heap.push(Reverse((nc, ni, nj)));
                }
            }
        }
        for (d, c) in dist.iter_mut().zip(cost) {
            if c != u64::MAX {
                *d = c as f32 / 1000.0 * self.resolution;
            }
        }
        dist
    }
}
