//! The GeoSem map (paper, section IV.B): the robot starts at the origin,
//! poses follow from discrete moves on a square lattice of side M with 45
//! or 90 degree headings, and every visited location keeps the tuple
//! (headings seen, objects with confidence, landmark score). The map also
//! answers the questions the rules ask of it: is the scan here full, which
//! visited places still have promising headings to backtrack to, how to get
//! there along the path already travelled, and how to go around an obstacle.

use crate::types::{Action, Outcome, Pose};
use std::collections::{BTreeMap, HashMap, HashSet, VecDeque};

/// The eight lattice neighbours, counter-clockwise from +x (heading order).
pub(crate) const EIGHT: [(i32, i32); 8] = [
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
    pub const BYPASS: &'static str = "bypass";
    /// The way back to a promising visited place ([`GeoSemMap::backtrack_plan`]).
    pub const BACKTRACK: &'static str = "backtrack";
    /// Every kind: what `plan_step` facts carry, and the pseudo-action a
    /// rule proposes to start one.
    pub const KINDS: [&'static str; 2] = [Plan::BYPASS, Plan::BACKTRACK];
}

#[derive(Debug, Clone)]
pub struct GeoSemMap {
    headings: u8,
    step_m: f64,
    pose: Pose,
    cells: HashMap<(i32, i32), Cell>,
    /// Moves that worked, counted both ways (the graph itself is the
    /// cells' link bits): a key for caches of searches over the graph.
    link_count: usize,
    path: Vec<Pose>,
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
            cells: HashMap::new(),
            link_count: 0,
            path: vec![Pose {
                x: 0,
                y: 0,
                heading: 0,
            }],
        };
        m.cell_mut((0, 0)).visits = 1;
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
        self.cells.iter()
    }
    pub fn cell(&self, at: (i32, i32)) -> Option<&Cell> {
        self.cells.get(&at)
    }
    pub fn len(&self) -> usize {
        self.cells.len()
    }
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    fn cell_mut(&mut self, at: (i32, i32)) -> &mut Cell {
        let n = self.headings as usize;
        self.cells.entry(at).or_insert_with(|| Cell {
            heading_score: vec![0.0; n],
            heading_free: vec![f64::NAN; n],
            ..Cell::default()
        })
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
        let seen = self
            .cells
            .get(&(p.x, p.y))
            .map_or(0, |c| c.seen.count_ones()) as i64;
        let r = radius_m / self.step_m;
        let nearby = self.cells.iter().any(|(&(x, y), c)| {
            let d = (((x - p.x) as f64).powi(2) + ((y - p.y) as f64).powi(2)).sqrt();
            d <= r && (c.seen as u32 & full) == full
        });
        (seen, self.headings as i64, nearby as i64)
    }

    pub fn visited(&self, at: (i32, i32)) -> bool {
        self.cells.get(&at).is_some_and(|c| c.visits > 0)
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
    pub fn frontier(&self, min_free: f64) -> Vec<((i32, i32), u8, f64)> {
        let mut out = Vec::new();
        for (&at, c) in &self.cells {
            if c.visits == 0 {
                continue;
            }
            for h in 0..self.headings {
                let bit = 1u16 << h;
                if c.seen & bit == 0 || c.blocked & bit != 0 || c.taken & bit != 0 {
                    continue;
                }
                let free = c.heading_free[h as usize];
                // NaN (never looked that way) is not free.
                if free.is_nan() || free < min_free {
                    continue;
                }
                let (dx, dy) = self.delta(h);
                if self.visited((at.0 + dx, at.1 + dy)) {
                    continue;
                }
                out.push((at, h, c.heading_score[h as usize]));
            }
        }
        out.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.cmp(&b.1)));
        out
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
            let links = self.cells.get(&at).map_or(0, |c| c.links);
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
    fn path_from_distances(
        &self,
        dist: &HashMap<(i32, i32), usize>,
        goal: (i32, i32),
    ) -> Option<Vec<(i32, i32)>> {
        let mut cur = goal;
        let mut d = *dist.get(&goal)?;
        let mut path = vec![goal];
        while d > 0 {
            let links = self.cells.get(&cur).map_or(0, |c| c.links);
            let prev = EIGHT.iter().enumerate().find_map(|(k, (dx, dy))| {
                let n = (cur.0 + dx, cur.1 + dy);
                (links & (1 << k) != 0 && dist.get(&n) == Some(&(d - 1))).then_some(n)
            })?;
            path.push(prev);
            cur = prev;
            d -= 1;
        }
        path.reverse();
        Some(path)
    }

    /// Path lengths (in moves) over the travelled graph from the current
    /// location to every location reachable on it: one breadth-first search.
    pub fn distances(&self) -> HashMap<(i32, i32), usize> {
        let start = (self.pose.x, self.pose.y);
        let mut dist = HashMap::with_capacity(self.cells.len());
        dist.insert(start, 0usize);
        let mut queue = VecDeque::from([(start, 0usize)]);
        while let Some((at, d)) = queue.pop_front() {
            let links = self.cells.get(&at).map_or(0, |c| c.links);
            for (k, (dx, dy)) in EIGHT.iter().enumerate() {
                if links & (1 << k) == 0 {
                    continue;
                }
                let next = (at.0 + dx, at.1 + dy);
                if let std::collections::hash_map::Entry::Vacant(e) = dist.entry(next) {
                    e.insert(d + 1);
                    queue.push_back((next, d + 1));
                }
            }
        }
        dist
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
        let n = self.headings as i32;
        let d = ((to as i32 - from as i32) % n + n) % n;
        if d <= n / 2 {
            vec![Action::RotateLeft; d as usize]
        } else {
            vec![Action::RotateRight; (n - d) as usize]
        }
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
        distances: Option<&HashMap<(i32, i32), usize>>,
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
        let c = self.cells.get(&(p.x, p.y))?;
        (0..self.headings)
            .filter(|h| c.taken & (1 << h) == 0 && c.blocked & (1 << h) == 0)
            .map(|h| (h, c.heading_score[h as usize]))
            .filter(|(_, s)| *s > 0.0)
            .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn ninety_degree_lattice_has_four_headings() {
        let mut m = GeoSemMap::new(4, 0.5);
        m.apply(Action::RotateLeft, Outcome::Moved);
        m.apply(Action::Forward, Outcome::Moved);
        assert_eq!((m.pose().x, m.pose().y), (0, 1));
        assert_eq!(m.turns(0, 3), vec![Action::RotateRight]);
    }
}
