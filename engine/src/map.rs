//! The GeoSem map (paper, section IV.B): the robot starts at the origin,
//! poses follow from discrete moves on a square lattice of side M with 45
//! or 90 degree headings, and every visited location keeps the tuple
//! (headings seen, objects with confidence, landmark score). The map also
//! answers the questions the rules ask of it: is the scan here full, which
//! visited places still have promising headings to backtrack to, how to get
//! there along the path already travelled, and how to go around an obstacle.
//!
//! What a decision asks of the map costs what changed, not the map's size:
//! the cells sit in a dense array over the lattice (the travelled graph's
//! breadth-first search steps over it without hashing), the frontier is a
//! set kept up to date as cells change, and "a fully scanned location
//! nearby" looks only at the locations within the radius.

use crate::grid::Dense;
use crate::types::{Action, Outcome, Pose};
use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet, VecDeque};

/// The eight lattice neighbours, counter-clockwise from +x (heading order):
/// the one table of forward steps, the simulator's lattice included.
pub const EIGHT: [(i32, i32); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// What the map keeps for one location.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Cell {
    pub visits: u32,
    /// Bit h set: heading h was looked at from here.
    pub seen: u16,
    /// Bit h set: a forward move at heading h from here was blocked.
    pub blocked: u16,
    /// Bit h set: the robot left this location moving at heading h.
    pub taken: u16,
    /// Bit k set: a move to the neighbour in direction k of the eight
    /// (east first, counter-clockwise) worked: the graph backtracking walks on.
    pub links: u8,
    /// The best relational score (RP x confidence) seen per heading.
    pub heading_score: Vec<f64>,
    /// Free space seen straight ahead per heading, metres.
    pub heading_free: Vec<f64>,
    /// Objects seen from here with their best confidence.
    pub objects: BTreeMap<String, f32>,
    /// The paper's landmark score, and its part without the rotation term.
    pub landmark: f64,
    pub semantic: f64,
}

/// A multi-step manoeuvre the rules asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub kind: String,
    pub steps: VecDeque<Action>,
}

impl Plan {
    /// The Manhattan block around an obstacle ([`GeoSemMap::bypass_plan`]).
    pub const BYPASS: &'static str = crate::names::PLAN_BYPASS;
    /// The way back to a promising visited place ([`GeoSemMap::backtrack_plan`]).
    pub const BACKTRACK: &'static str = crate::names::PLAN_BACKTRACK;
    /// Every kind: what `plan_step` facts carry, and the pseudo-action a
    /// rule proposes to start one.
    pub const KINDS: [&'static str; 2] = crate::names::PLANS;
}

/// One lattice location of the dense array: 1 + the index of its cell
/// (0: no cell), and the cell's link bits (the graph searches walk on).
#[derive(Debug, Clone, Copy, Default)]
struct Slot {
    cell: u32,
    links: u8,
    /// Listed in `GeoSemMap::full`.
    full: bool,
}

/// Path lengths (in moves) over the travelled graph from one location
/// ([`GeoSemMap::distances`]): a dense array over the lattice, filled by a
/// breadth-first search that can stop once the locations asked for are
/// reached and go on later ([`GeoSemMap::extend_distances`]).
#[derive(Debug, Clone, Default)]
pub struct Distances {
    start: (i32, i32),
    /// `(x0, y0, width, height)` of `dist`.
    area: (i32, i32, i32, i32),
    /// Per location, row by row; `u32::MAX`: not reached (yet).
    dist: Vec<u32>,
    /// The search's queue: every location reached, in order; those before
    /// `head` have been expanded.
    queue: Vec<usize>,
    head: usize,
}

impl Distances {
    /// The path length to `at`, `None` when it is not reachable (or, in a
    /// search not run to the end, not reached yet).
    pub fn get(&self, at: (i32, i32)) -> Option<usize> {
        if at == self.start {
            return Some(0);
        }
        let (x0, y0, w, h) = self.area;
        let (i, j) = (at.0 as i64 - x0 as i64, at.1 as i64 - y0 as i64);
        if i < 0 || j < 0 || i >= w as i64 || j >= h as i64 {
            return None;
        }
        match self.dist[(j * w as i64 + i) as usize] {
            u32::MAX => None,
            d => Some(d as usize),
        }
    }

    /// How many locations are reached (the start included): every
    /// reachable one once the search is complete.
    pub fn len(&self) -> usize {
        self.queue.len().max(1)
    }

    pub fn is_empty(&self) -> bool {
        false
    }

    /// Every reachable location has been reached.
    pub fn is_complete(&self) -> bool {
        self.head >= self.queue.len()
    }
}

#[derive(Debug, Clone)]
pub struct GeoSemMap {
    headings: u8,
    step_m: f64,
    pose: Pose,
    /// The cells in the order they were made, and their locations.
    cells: Vec<Cell>,
    at: Vec<(i32, i32)>,
    /// The lattice: which cell is where, and its links.
    slots: Dense<Slot>,
    /// Moves that worked, counted both ways (the graph itself is the
    /// cells' link bits): a key for caches of searches over the graph.
    link_count: usize,
    path: Vec<Pose>,
    /// The (location, heading) pairs that are frontiers at any clearance
    /// (see [`GeoSemMap::frontier`]), in the order `frontier` gives them;
    /// updated whenever a cell changes.
    open: BTreeSet<((i32, i32), u8)>,
    /// The fully scanned locations, in the order they became so.
    full: Vec<(i32, i32)>,
}

impl GeoSemMap {
    pub fn new(headings: u8, step_m: f64) -> Self {
        let mut m = GeoSemMap {
            headings,
            step_m,
            pose: Pose {
                x: 0,
                y: 0,
                heading: 0,
            },
            cells: Vec::new(),
            at: Vec::new(),
            slots: Dense::default(),
            link_count: 0,
            path: vec![Pose {
                x: 0,
                y: 0,
                heading: 0,
            }],
            open: BTreeSet::new(),
            full: Vec::new(),
        };
        m.cell_mut((0, 0)).visits = 1;
        m.refresh_around((0, 0));
        m
    }

    pub fn pose(&self) -> Pose {
        self.pose
    }
    pub fn headings(&self) -> u8 {
        self.headings
    }
    pub fn step_m(&self) -> f64 {
        self.step_m
    }
    /// Every pose the robot was in, in order.
    pub fn path(&self) -> &[Pose] {
        &self.path
    }
    pub fn cells(&self) -> impl Iterator<Item = (&(i32, i32), &Cell)> {
        self.at.iter().zip(self.cells.iter())
    }
    pub fn cell(&self, at: (i32, i32)) -> Option<&Cell> {
        self.index(at).map(|k| &self.cells[k])
    }

    fn index(&self, at: (i32, i32)) -> Option<usize> {
        match self.slots.get(at).cell {
            0 => None,
            k => Some(k as usize - 1),
        }
    }
    pub fn len(&self) -> usize {
        self.cells.len()
    }
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    fn cell_mut(&mut self, at: (i32, i32)) -> &mut Cell {
        let k = match self.index(at) {
            Some(k) => k,
            None => {
                let n = self.headings as usize;
                self.cells.push(Cell {
                    heading_score: vec![0.0; n],
                    heading_free: vec![f64::NAN; n],
                    ..Cell::default()
                });
                self.at.push(at);
                let k = self.cells.len() - 1;
                self.slots.get_mut(at).cell = k as u32 + 1;
                k
            }
        };
        &mut self.cells[k]
    }

    /// Whether `(at, h)` is a frontier at some clearance: seen from a
    /// visited location with a free-space reading, not blocked, not
    /// taken, toward a location not visited.
    fn is_open(&self, at: (i32, i32), h: u8) -> bool {
        let Some(c) = self.cell(at) else {
            return false;
        };
        let bit = 1u16 << h;
        if c.visits == 0 || c.seen & bit == 0 || c.blocked & bit != 0 || c.taken & bit != 0 {
            return false;
        }
        // NaN (never looked that way) is not free.
        if c.heading_free[h as usize].is_nan() {
            return false;
        }
        let (dx, dy) = self.delta(h);
        !self.visited((at.0 + dx, at.1 + dy))
    }

    /// Bring the frontier pairs and the scanned list of `at` up to date.
    fn refresh(&mut self, at: (i32, i32)) {
        for h in 0..self.headings {
            if self.is_open(at, h) {
                self.open.insert((at, h));
            } else {
                self.open.remove(&(at, h));
            }
        }
        let full = (1u32 << self.headings) - 1;
        if let Some(k) = self.index(at) {
            let c = &self.cells[k];
            // Listed once: seen bits are never cleared.
            if (c.seen as u32 & full) == full && !self.slots.get(at).full {
                self.slots.get_mut(at).full = true;
                self.full.push(at);
            }
        }
    }

    /// [`GeoSemMap::refresh`] `at` and its eight neighbours (whose pairs
    /// toward `at` change when it becomes visited).
    fn refresh_around(&mut self, at: (i32, i32)) {
        self.refresh(at);
        for (dx, dy) in EIGHT {
            let n = (at.0 + dx, at.1 + dy);
            if self.index(n).is_some() {
                self.refresh(n);
            }
        }
    }

    /// Lattice offset of one forward step at `heading`.
    pub fn delta(&self, heading: u8) -> (i32, i32) {
        let eighth = if self.headings == 4 {
            heading * 2
        } else {
            heading
        } % 8;
        match eighth {
            0 => (1, 0),
            1 => (1, 1),
            2 => (0, 1),
            3 => (-1, 1),
            4 => (-1, 0),
            5 => (-1, -1),
            6 => (0, -1),
            _ => (1, -1),
        }
    }

    /// Metric position of a lattice location, metres (x forward at the start).
    pub fn metric(&self, at: (i32, i32)) -> (f64, f64) {
        (at.0 as f64 * self.step_m, at.1 as f64 * self.step_m)
    }

    /// Dead reckoning: apply the outcome of `action` to the pose.
    pub fn apply(&mut self, action: Action, outcome: Outcome) {
        let p = self.pose;
        let here = (p.x, p.y);
        let h = self.headings;
        match (action, outcome) {
            (_, Outcome::Start) | (Action::Stop(_), _) => {}
            // A turn that made no progress (a stalled base closed on its
            // odometry) leaves the heading.
            (Action::RotateLeft | Action::RotateRight, Outcome::Blocked) => {}
            (Action::RotateLeft, _) => self.pose.heading = (p.heading + 1) % h,
            (Action::RotateRight, _) => self.pose.heading = (p.heading + h - 1) % h,
            (Action::Forward | Action::Backward, Outcome::Blocked) => {
                let dir = if action == Action::Forward {
                    p.heading
                } else {
                    (p.heading + h / 2) % h
                };
                self.cell_mut(here).blocked |= 1 << dir;
                self.refresh(here);
            }
            (Action::Forward | Action::Backward, Outcome::Moved) => {
                let dir = if action == Action::Forward {
                    p.heading
                } else {
                    (p.heading + h / 2) % h
                };
                let (dx, dy) = self.delta(dir);
                let next = (p.x + dx, p.y + dy);
                self.cell_mut(here).taken |= 1 << dir;
                self.link(here, next);
                self.cell_mut(next).visits += 1;
                self.refresh(here);
                self.refresh_around(next);
                self.pose.x = next.0;
                self.pose.y = next.1;
            }
        }
        if self.path.last() != Some(&self.pose) {
            self.path.push(self.pose);
        }
    }

    /// A measured pose replaces the dead-reckoned one (odometry disagrees):
    /// the robot is there now; no link is assumed from where it was.
    pub fn relocate(&mut self, pose: Pose) {
        let h = self.headings.max(1);
        let pose = Pose {
            heading: pose.heading % h,
            ..pose
        };
        if pose == self.pose {
            return;
        }
        if (pose.x, pose.y) != (self.pose.x, self.pose.y) {
            self.cell_mut((pose.x, pose.y)).visits += 1;
            self.refresh_around((pose.x, pose.y));
        }
        self.pose = pose;
        self.path.push(pose);
    }

    /// Record what was seen at the current pose.
    pub fn record_view(&mut self, objects: &[(String, f32)], best_score: f64, free_ahead: f64) {
        let p = self.pose;
        let cell = self.cell_mut((p.x, p.y));
        let h = p.heading as usize;
        cell.seen |= 1 << h;
        if best_score > cell.heading_score[h] {
            cell.heading_score[h] = best_score;
        }
        cell.heading_free[h] = free_ahead;
        for (class, conf) in objects {
            let e = cell.objects.entry(class.clone()).or_insert(0.0);
            if *conf > *e {
                *e = *conf;
            }
        }
        self.refresh((p.x, p.y));
    }

    pub fn record_landmark(&mut self, landmark: f64, semantic: f64) {
        let p = self.pose;
        let cell = self.cell_mut((p.x, p.y));
        cell.landmark = landmark;
        cell.semantic = cell.semantic.max(semantic);
    }

    /// (headings seen here, headings in a full turn, 1 if a fully scanned
    /// location lies within `radius_m`).
    pub fn scan_state(&self, radius_m: f64) -> (i64, i64, i64) {
        let p = self.pose;
        let full = (1u32 << self.headings) - 1;
        let seen = self.cell((p.x, p.y)).map_or(0, |c| c.seen.count_ones()) as i64;
        let r = radius_m / self.step_m;
        let within = |(x, y): (i32, i32)| {
            let d = (((x - p.x) as f64).powi(2) + ((y - p.y) as f64).powi(2)).sqrt();
            d <= r
        };
        let is_full = |at: (i32, i32)| {
            self.cell(at)
                .is_some_and(|c| (c.seen as u32 & full) == full)
        };
        // The locations within the radius, or the scanned ones when they
        // are fewer: the same answer.
        let k = if (0.0..1.0e4).contains(&r) {
            Some(r.floor() as i32)
        } else {
            None
        };
        let nearby = match k {
            Some(k) if ((2 * k as i64 + 1).pow(2) as usize) < self.full.len() => (-k..=k)
                .flat_map(|dx| (-k..=k).map(move |dy| (p.x + dx, p.y + dy)))
                .any(|at| within(at) && is_full(at)),
            _ => self.full.iter().any(|&at| within(at)),
        };
        (seen, self.headings as i64, nearby as i64)
    }

    pub fn visited(&self, at: (i32, i32)) -> bool {
        self.cell(at).is_some_and(|c| c.visits > 0)
    }

    /// The unvisited part of the locations along a ray from the current
    /// pose, `bearing` radians left of the heading, up to `range_m`.
    pub fn novelty(&self, bearing: f64, range_m: f64) -> f64 {
        let p = self.pose;
        let turn = std::f64::consts::TAU / self.headings as f64;
        let angle = p.heading as f64 * turn + bearing;
        let (dx, dy) = (angle.cos(), angle.sin());
        let here = (p.x, p.y);
        let mut cells: Vec<(i32, i32)> = Vec::new();
        let steps = (range_m / self.step_m * 2.0).ceil() as i32;
        for k in 1..=steps {
            let t = k as f64 * 0.5;
            let c = (
                (p.x as f64 + dx * t).round() as i32,
                (p.y as f64 + dy * t).round() as i32,
            );
            if c != here && !cells.contains(&c) {
                cells.push(c);
            }
        }
        if cells.is_empty() {
            return 1.0;
        }
        let new = cells.iter().filter(|c| !self.visited(**c)).count();
        new as f64 / cells.len() as f64
    }

    /// The location one step ahead was visited.
    pub fn ahead_visited(&self) -> bool {
        let p = self.pose;
        let (dx, dy) = self.delta(p.heading);
        self.visited((p.x + dx, p.y + dy))
    }

    /// Unexplored (location, heading) pairs: seen with free space ahead, not
    /// blocked, leading to a location not visited yet.
    /// In order of location, then heading.
    pub fn frontier(&self, min_free: f64) -> Vec<((i32, i32), u8, f64)> {
        self.open
            .iter()
            .filter_map(|&(at, h)| {
                let c = self.cell(at)?;
                let free = c.heading_free[h as usize];
                // Not less (a NaN passes, as it did).
                (free.partial_cmp(&min_free) != Some(std::cmp::Ordering::Less))
                    .then(|| (at, h, c.heading_score[h as usize]))
            })
            .collect()
    }

    /// Shortest path over moves already made, from the current location.
    pub fn path_to(&self, goal: (i32, i32)) -> Option<Vec<(i32, i32)>> {
        let start = (self.pose.x, self.pose.y);
        let mut prev: HashMap<(i32, i32), (i32, i32)> = HashMap::new();
        let mut queue = VecDeque::from([start]);
        let mut seen = HashSet::from([start]);
        while let Some(at) = queue.pop_front() {
            if at == goal {
                let mut path = vec![at];
                let mut cur = at;
                while let Some(&p) = prev.get(&cur) {
                    path.push(p);
                    cur = p;
                }
                path.reverse();
                return Some(path);
            }
            let links = self.cell(at).map_or(0, |c| c.links);
            for (k, (dx, dy)) in EIGHT.iter().enumerate() {
                let next = (at.0 + dx, at.1 + dy);
                if links & (1 << k) != 0 && seen.insert(next) {
                    prev.insert(next, at);
                    queue.push_back(next);
                }
            }
        }
        None
    }

    /// The path to `goal` read off a distance map: from the goal, step to a
    /// linked neighbour one move nearer, until the start.
    fn path_from_distances(&self, dist: &Distances, goal: (i32, i32)) -> Option<Vec<(i32, i32)>> {
        let mut cur = goal;
        let mut d = dist.get(goal)?;
        let mut path = vec![goal];
        while d > 0 {
            let links = self.cell(cur).map_or(0, |c| c.links);
            let prev = EIGHT.iter().enumerate().find_map(|(k, (dx, dy))| {
                let n = (cur.0 + dx, cur.1 + dy);
                (links & (1 << k) != 0 && dist.get(n) == Some(d - 1)).then_some(n)
            })?;
            path.push(prev);
            cur = prev;
            d -= 1;
        }
        path.reverse();
        Some(path)
    }

    /// Path lengths (in moves) over the travelled graph from the current
    /// location to every location reachable on it: one breadth-first search
    /// over the dense lattice (a link always leads to a location in it).
    pub fn distances(&self) -> Distances {
        let mut d = self.start_distances();
        self.extend_distances(&mut d, None);
        d
    }

    /// A search from the current location that has not run yet (only the
    /// start is reached); [`GeoSemMap::extend_distances`] runs it.
    pub fn start_distances(&self) -> Distances {
        let start = (self.pose.x, self.pose.y);
        let ((x0, y0, w, h), slots) = self.slots.raw();
        let mut out = Distances {
            start,
            area: (x0, y0, w, h),
            dist: vec![u32::MAX; slots.len()],
            queue: Vec::new(),
            head: 0,
        };
        if let Some(s) = self.slots.index(start) {
            out.dist[s] = 0;
            out.queue.push(s);
        }
        out
    }

    /// `d` was started here and on this map's lattice as it is now, so
    /// [`GeoSemMap::extend_distances`] may go on with it (the caller knows
    /// no move was recorded since).
    pub fn distances_fit(&self, d: &Distances) -> bool {
        d.start == (self.pose.x, self.pose.y) && d.area == self.slots.raw().0
    }

    /// Run the search `d` on until every location of `until` is reached, or
    /// to the end (`None`, or a location that is not reachable). The
    /// distances are those of the whole search: a location's path length
    /// is final once reached, and every location nearer than the farthest
    /// one asked for is reached too (paths back from it are complete). `d`
    /// must fit the map ([`GeoSemMap::distances_fit`]) and no move may have
    /// been recorded since it started.
    pub fn extend_distances(&self, d: &mut Distances, until: Option<&[(i32, i32)]>) {
        let ((_, _, w, _), slots) = self.slots.raw();
        let step: [isize; 8] = EIGHT.map(|(dx, dy)| dx as isize + dy as isize * w as isize);
        let all_reached =
            |d: &Distances| until.is_some_and(|u| u.iter().all(|&t| d.get(t).is_some()));
        if all_reached(d) {
            return;
        }
        // Checked once per breadth-first layer: the locations asked for are
        // few, a layer is many.
        let mut layer = d.queue.get(d.head).map_or(0, |&at| d.dist[at]);
        while d.head < d.queue.len() {
            let at = d.queue[d.head];
            if d.dist[at] != layer {
                layer = d.dist[at];
                if all_reached(d) {
                    return;
                }
            }
            d.head += 1;
            let next_d = d.dist[at] + 1;
            let links = slots[at].links;
            for (k, off) in step.iter().enumerate() {
                if links & (1 << k) == 0 {
                    continue;
                }
                let next = (at as isize + off) as usize;
                if d.dist[next] == u32::MAX {
                    d.dist[next] = next_d;
                    d.queue.push(next);
                }
            }
        }
    }

    /// How many moves are recorded (both ways): changes when the graph does.
    pub fn link_count(&self) -> usize {
        self.link_count
    }

    /// Record a move between two locations as travelled (for tests and
    /// benches that build a map without driving it).
    pub fn add_edge(&mut self, a: (i32, i32), b: (i32, i32)) {
        self.cell_mut(a).visits += 1;
        self.cell_mut(b).visits += 1;
        self.link(a, b);
        self.refresh_around(a);
        self.refresh_around(b);
    }

    fn link(&mut self, a: (i32, i32), b: (i32, i32)) {
        let dir = |from: (i32, i32), to: (i32, i32)| {
            EIGHT
                .iter()
                .position(|&(dx, dy)| (from.0 + dx, from.1 + dy) == to)
        };
        if let (Some(ab), Some(ba)) = (dir(a, b), dir(b, a)) {
            for (at, bit) in [(a, 1 << ab), (b, 1 << ba)] {
                let c = self.cell_mut(at);
                if c.links & bit == 0 {
                    c.links |= bit;
                    self.link_count += 1;
                }
                self.slots.get_mut(at).links |= bit;
            }
        }
    }

    /// The heading (in this map's units) of a one-step move `from -> to`.
    fn heading_of(&self, from: (i32, i32), to: (i32, i32)) -> Option<u8> {
        (0..self.headings).find(|&h| {
            let (dx, dy) = self.delta(h);
            (from.0 + dx, from.1 + dy) == to
        })
    }

    /// Turns (shortest way) from heading `from` to `to`.
    pub fn turns(&self, from: u8, to: u8) -> Vec<Action> {
        turns_between(from, to, self.headings)
    }

    /// The first turn toward heading `to`, or `Forward` when facing it.
    pub fn turn_toward(&self, to: u8) -> Action {
        self.turns(self.pose.heading, to)
            .first()
            .copied()
            .unwrap_or(Action::Forward)
    }

    /// A plan that walks the travelled path to `goal`, faces `heading` and
    /// steps that way: the step into the unexplored direction is what the
    /// backtrack was for, and taking it (or finding it blocked) spends the
    /// candidate, so the next backtrack goes somewhere else.
    pub fn backtrack_plan(&self, goal: (i32, i32), heading: u8) -> Option<Plan> {
        self.backtrack_plan_with(goal, heading, None)
    }

    /// As [`GeoSemMap::backtrack_plan`], walking back from the goal over
    /// `distances` (from [`GeoSemMap::distances`] at the current pose) when
    /// given, instead of a new search.
    pub fn backtrack_plan_with(
        &self,
        goal: (i32, i32),
        heading: u8,
        distances: Option<&Distances>,
    ) -> Option<Plan> {
        let path = match distances {
            Some(d) => self.path_from_distances(d, goal)?,
            None => self.path_to(goal)?,
        };
        let mut steps = VecDeque::new();
        let mut h = self.pose.heading;
        for w in path.windows(2) {
            let need = self.heading_of(w[0], w[1])?;
            steps.extend(self.turns(h, need));
            steps.push_back(Action::Forward);
            h = need;
        }
        steps.extend(self.turns(h, heading));
        steps.push_back(Action::Forward);
        Some(Plan {
            kind: Plan::BACKTRACK.into(),
            steps,
        })
    }

    /// The paper's "Manhattan block": a quarter turn toward `left` (or
    /// right), two steps, a quarter turn back, two steps.
    pub fn bypass_plan(&self, left: bool) -> Plan {
        let quarter = (self.headings / 4) as usize;
        let (out, back) = if left {
            (Action::RotateLeft, Action::RotateRight)
        } else {
            (Action::RotateRight, Action::RotateLeft)
        };
        let mut steps = VecDeque::new();
        steps.extend(std::iter::repeat_n(out, quarter));
        steps.extend([Action::Forward, Action::Forward]);
        steps.extend(std::iter::repeat_n(back, quarter));
        steps.extend([Action::Forward, Action::Forward]);
        Plan {
            kind: Plan::BYPASS.into(),
            steps,
        }
    }

    /// The heading with the best remembered score at the current location,
    /// among those not taken yet nor blocked.
    pub fn best_heading_here(&self) -> Option<(u8, f64)> {
        let p = self.pose;
        let c = self.cell((p.x, p.y))?;
        (0..self.headings)
            .filter(|h| c.taken & (1 << h) == 0 && c.blocked & (1 << h) == 0)
            .map(|h| (h, c.heading_score[h as usize]))
            .filter(|(_, s)| *s > 0.0)
            .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
    }
}

/// The rotations from heading `from` to `to` the short way round (left on
/// a tie), with `headings` headings on the lattice: what a robot on the
/// engine's lattice turns, whoever plans it (the map, the bench's oracle).
pub fn turns_between(from: u8, to: u8, headings: u8) -> Vec<Action> {
    let n = headings.max(1) as i32;
    let d = (to as i32 - from as i32).rem_euclid(n);
    if d <= n / 2 {
        vec![Action::RotateLeft; d as usize]
    } else {
        vec![Action::RotateRight; (n - d) as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turns_go_the_short_way_round_and_left_on_a_tie() {
        use Action::{RotateLeft as L, RotateRight as R};
        assert_eq!(turns_between(0, 2, 8), vec![L, L]);
        assert_eq!(turns_between(1, 7, 8), vec![R, R]);
        assert_eq!(turns_between(3, 3, 8), vec![]);
        assert_eq!(turns_between(0, 2, 4), vec![L, L]);
        assert_eq!(turns_between(0, 3, 4), vec![R]);
        // No headings is no lattice: no turn, no panic.
        assert_eq!(turns_between(1, 2, 0), vec![]);
    }

    #[test]
    fn a_blocked_turn_keeps_the_heading_and_a_measured_pose_replaces_dead_reckoning() {
        let mut m = GeoSemMap::new(8, 0.25);
        m.apply(Action::RotateLeft, Outcome::Blocked);
        assert_eq!(m.pose().heading, 0);
        m.apply(Action::RotateLeft, Outcome::Moved);
        assert_eq!(m.pose().heading, 1);
        m.apply(Action::Forward, Outcome::Moved);
        // The odometry says the step stalled: still at the start, heading 1.
        m.relocate(Pose {
            x: 0,
            y: 0,
            heading: 9,
        });
        assert_eq!((m.pose().x, m.pose().y, m.pose().heading), (0, 0, 1));
        assert_eq!(m.path().last(), Some(&m.pose()));
        let n = m.path().len();
        m.relocate(m.pose());
        assert_eq!(m.path().len(), n, "the same pose is no new entry");
    }

    #[test]
    fn dead_reckoning_follows_discrete_moves() {
        let mut m = GeoSemMap::new(8, 0.25);
        m.apply(Action::Forward, Outcome::Moved);
        assert_eq!((m.pose().x, m.pose().y), (1, 0));
        m.apply(Action::RotateLeft, Outcome::Moved);
        m.apply(Action::Forward, Outcome::Moved);
        assert_eq!((m.pose().x, m.pose().y, m.pose().heading), (2, 1, 1));
        m.apply(Action::Backward, Outcome::Moved);
        assert_eq!((m.pose().x, m.pose().y), (1, 0));
        m.apply(Action::RotateRight, Outcome::Moved);
        m.apply(Action::RotateRight, Outcome::Moved);
        assert_eq!(m.pose().heading, 7);
    }

    #[test]
    fn blocked_move_leaves_pose_and_marks_heading() {
        let mut m = GeoSemMap::new(8, 0.25);
        m.apply(Action::Forward, Outcome::Blocked);
        assert_eq!((m.pose().x, m.pose().y), (0, 0));
        assert_eq!(m.cell((0, 0)).unwrap().blocked, 1);
    }

    #[test]
    fn backtrack_plan_walks_the_travelled_path() {
        let mut m = GeoSemMap::new(8, 0.25);
        for a in [
            Action::Forward,
            Action::Forward,
            Action::RotateLeft,
            Action::RotateLeft,
            Action::Forward,
        ] {
            m.apply(a, Outcome::Moved);
        }
        assert_eq!((m.pose().x, m.pose().y), (2, 1));
        let plan = m.backtrack_plan((0, 0), 4).unwrap();
        let dist = m.distances();
        assert_eq!(
            m.backtrack_plan_with((0, 0), 4, Some(&dist)),
            Some(plan.clone())
        );
        let mut sim = m.clone();
        for a in plan.steps.iter().copied() {
            sim.apply(a, Outcome::Moved);
        }
        // Back at (0, 0), facing heading 4, one step taken that way.
        assert_eq!(plan.steps.back(), Some(&Action::Forward));
        assert_eq!((sim.pose().x, sim.pose().y, sim.pose().heading), (-1, 0, 4));
    }

    #[test]
    fn a_backtrack_spends_the_frontier_it_went_back_for() {
        // Regression: a plan that only turned toward the frontier left it a
        // candidate, and the robot backtracked to the same place forever.
        let mut m = GeoSemMap::new(8, 0.25);
        m.record_view(&[], 1.0, 3.0);
        m.apply(Action::RotateLeft, Outcome::Moved);
        m.apply(Action::RotateLeft, Outcome::Moved);
        m.apply(Action::Forward, Outcome::Moved);
        let before = m.frontier(0.5);
        assert!(
            before.iter().any(|&(at, h, _)| at == (0, 0) && h == 0),
            "{before:?}"
        );
        let plan = m.backtrack_plan((0, 0), 0).unwrap();
        for a in plan.steps.iter().copied() {
            m.apply(a, Outcome::Moved);
        }
        let after = m.frontier(0.5);
        assert!(
            !after.iter().any(|&(at, h, _)| at == (0, 0) && h == 0),
            "{after:?}"
        );
    }

    /// The frontier as it was computed before it was kept: a scan of
    /// every cell.
    fn frontier_by_scan(m: &GeoSemMap, min_free: f64) -> Vec<((i32, i32), u8, f64)> {
        let mut out = Vec::new();
        for (&at, c) in m.cells() {
            if c.visits == 0 {
                continue;
            }
            for h in 0..m.headings() {
                let bit = 1u16 << h;
                if c.seen & bit == 0 || c.blocked & bit != 0 || c.taken & bit != 0 {
                    continue;
                }
                let free = c.heading_free[h as usize];
                if free.is_nan() || free < min_free {
                    continue;
                }
                let (dx, dy) = m.delta(h);
                if m.visited((at.0 + dx, at.1 + dy)) {
                    continue;
                }
                out.push((at, h, c.heading_score[h as usize]));
            }
        }
        out.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.cmp(&b.1)));
        out
    }

    /// "A fully scanned location within the radius" by a scan of every cell.
    fn nearby_by_scan(m: &GeoSemMap, radius_m: f64) -> i64 {
        let p = m.pose();
        let full = (1u32 << m.headings()) - 1;
        let r = radius_m / m.step_m();
        m.cells().any(|(&(x, y), c)| {
            let d = (((x - p.x) as f64).powi(2) + ((y - p.y) as f64).powi(2)).sqrt();
            d <= r && (c.seen as u32 & full) == full
        }) as i64
    }

    /// Path lengths by a breadth-first search over hashed locations.
    fn distances_by_hash(m: &GeoSemMap) -> HashMap<(i32, i32), usize> {
        let start = (m.pose().x, m.pose().y);
        let mut dist = HashMap::from([(start, 0usize)]);
        let mut queue = VecDeque::from([start]);
        while let Some(at) = queue.pop_front() {
            let d = dist[&at];
            let links = m.cell(at).map_or(0, |c| c.links);
            for (k, (dx, dy)) in EIGHT.iter().enumerate() {
                let next = (at.0 + dx, at.1 + dy);
                if links & (1 << k) != 0 && !dist.contains_key(&next) {
                    dist.insert(next, d + 1);
                    queue.push_back(next);
                }
            }
        }
        dist
    }

    #[test]
    fn the_kept_frontier_scan_state_and_distances_are_what_a_scan_of_every_cell_gives() {
        for headings in [8u8, 4] {
            let mut m = GeoSemMap::new(headings, 0.25);
            // A fixed pseudo-random walk: turns, moves that work or are
            // blocked, views with and without free space, jumps.
            let mut x: u64 = 0x2545_f491_4f6c_dd1d;
            let mut next = || {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                x
            };
            for step in 0..3000 {
                let r = next();
                match r % 10 {
                    0 | 1 => m.apply(Action::RotateLeft, Outcome::Moved),
                    2 => m.apply(Action::RotateRight, Outcome::Moved),
                    3..=5 => m.apply(Action::Forward, Outcome::Moved),
                    6 => m.apply(Action::Forward, Outcome::Blocked),
                    7 => m.apply(Action::Backward, Outcome::Moved),
                    8 => {
                        let p = m.pose();
                        m.relocate(Pose {
                            x: p.x + (r >> 8) as i32 % 3 - 1,
                            y: p.y + (r >> 12) as i32 % 3 - 1,
                            heading: p.heading,
                        })
                    }
                    _ => {
                        let p = m.pose();
                        m.add_edge((p.x + 2, p.y), (p.x + 3, p.y + 1));
                    }
                }
                let free = [0.2, 0.6, 3.0, f64::INFINITY][(r >> 20) as usize % 4];
                m.record_view(&[], ((r >> 24) % 100) as f64 / 100.0, free);
                for min_free in [0.5, 0.0, f64::NAN] {
                    let kept = m.frontier(min_free);
                    let scanned = frontier_by_scan(&m, min_free);
                    assert_eq!(kept.len(), scanned.len(), "step {step}");
                    for (a, b) in kept.iter().zip(&scanned) {
                        assert!(a.0 == b.0 && a.1 == b.1 && a.2.to_bits() == b.2.to_bits());
                    }
                }
                for radius in [0.0, 0.3, 1.0, 100.0, f64::INFINITY, f64::NAN] {
                    assert_eq!(
                        m.scan_state(radius).2,
                        nearby_by_scan(&m, radius),
                        "step {step}"
                    );
                }
                if step % 50 == 0 {
                    let dense = m.distances();
                    let hashed = distances_by_hash(&m);
                    assert_eq!(dense.len(), hashed.len());
                    for (at, _) in m.cells() {
                        assert_eq!(dense.get(*at), hashed.get(at).copied(), "{at:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_search_stopped_at_the_locations_asked_for_gives_their_full_distances_and_paths() {
        // A 30 x 30 block of travelled links, and a wall-less detour.
        let mut m = GeoSemMap::new(8, 0.25);
        for x in 0..30 {
            for y in 0..30 {
                if x + 1 < 30 {
                    m.add_edge((x, y), (x + 1, y));
                }
                if y + 1 < 30 {
                    m.add_edge((x, y), (x, y + 1));
                }
            }
        }
        let full = m.distances();
        assert!(full.is_complete());
        let asked = [(3, 4), (5, 1)];
        let mut part = m.start_distances();
        m.extend_distances(&mut part, Some(&asked));
        assert!(!part.is_complete(), "stopped early");
        assert!(
            part.len() < full.len() / 4,
            "{} of {}",
            part.len(),
            full.len()
        );
        for at in asked {
            assert_eq!(part.get(at), full.get(at));
            assert_eq!(
                m.backtrack_plan_with(at, 2, Some(&part)),
                m.backtrack_plan_with(at, 2, Some(&full)),
            );
        }
        // Asking for more goes on from there, to the same distances.
        m.extend_distances(&mut part, Some(&[(20, 20)]));
        assert_eq!(part.get((20, 20)), full.get((20, 20)));
        // A location not reachable runs the search to the end.
        m.extend_distances(&mut part, Some(&[(100, 100)]));
        assert!(part.is_complete());
        assert_eq!(part.len(), full.len());
        for (at, _) in m.cells() {
            assert_eq!(part.get(*at), full.get(*at), "{at:?}");
        }
        assert!(m.distances_fit(&part));
        m.apply(Action::Forward, Outcome::Moved);
        assert!(!m.distances_fit(&part), "started elsewhere");
    }

    #[test]
    fn ninety_degree_lattice_has_four_headings() {
        let mut m = GeoSemMap::new(4, 0.5);
        m.apply(Action::RotateLeft, Outcome::Moved);
        m.apply(Action::Forward, Outcome::Moved);
        assert_eq!((m.pose().x, m.pose().y), (0, 1));
        assert_eq!(m.turns(0, 3), vec![Action::RotateRight]);
    }
}
