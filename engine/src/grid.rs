//! The floor grid: the geometric half of the GeoSem map at a finer scale.
//! Every image column's floor boundary (the free-space estimator's
//! per-column reading) is cast as a ray into an occupancy grid in the start
//! frame: floor up to the boundary, an obstacle at it. From the grid the
//! engine answers "where is the nearest place not seen yet, and how do I get
//! there": a cheapest path over (lattice location, heading) states in
//! seconds of turning and driving to a state facing unknown floor (a
//! frontier, Yamauchi 1997). The rules decide whether to take it.
//!
//! The grid and the search's tables are dense arrays, not hash maps: a
//! search touches every known state, and hashing each of them made the
//! slowest decisions of an episode take over 10 ms.
//!
//! A search for a frontier that finds none has looked at every state it can
//! reach; until the grid changes, a search from any of those states finds
//! none either (unless the first one's start is a frontier itself), so it is
//! not run again. Once the reachable floor is used up, that was two full
//! searches (28-31 thousand states) on every decision.

use crate::types::{Action, Pose};
use std::cell::RefCell;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashSet, VecDeque};

/// Range up to which a floor boundary is trusted, metres.
const RANGE: f64 = 3.0;
/// Every how many image columns a ray is cast.
const COLUMN_STRIDE: usize = 4;
/// When no way keeps the robot's radius from obstacles, one keeping this
/// part of it (the grid is coarse; blocked moves are remembered).
const TIGHT: f64 = 0.6;
/// At most this many states are expanded by one search.
const MAX_EXPANDED: usize = 200_000;

/// A lattice location and heading.
pub type State = (i32, i32, u8);

trait IntoPose {
    fn into_pose(self) -> Pose;
}
impl IntoPose for State {
    fn into_pose(self) -> Pose {
        Pose {
            x: self.0,
            y: self.1,
            heading: self.2,
        }
    }
}

/// The way to the nearest frontier.
#[derive(Debug, Clone, PartialEq)]
pub struct ExplorePlan {
    pub steps: VecDeque<Action>,
    /// The state the plan ends in, facing unknown floor.
    pub goal: State,
    /// Seconds of turning and driving.
    pub cost: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum CellState {
    Unknown,
    Free,
    Occupied,
}

/// A 2-D array over integer coordinates that grows to hold what is
/// written; reads outside it give `T::default()`.
#[derive(Debug, Clone, Default)]
pub(crate) struct Dense<T> {
    x0: i32,
    y0: i32,
    w: i32,
    h: i32,
    data: Vec<T>,
}

impl<T: Copy + Default> Dense<T> {
    pub(crate) fn index(&self, c: (i32, i32)) -> Option<usize> {
        // Wide: any i32 coordinate is asked about, far ones included.
        let (i, j) = (c.0 as i64 - self.x0 as i64, c.1 as i64 - self.y0 as i64);
        let (w, h) = (self.w as i64, self.h as i64);
        (i >= 0 && j >= 0 && i < w && j < h).then(|| (j * w + i) as usize)
    }

    pub(crate) fn get(&self, c: (i32, i32)) -> T {
        self.index(c).map_or_else(T::default, |k| self.data[k])
    }

    pub(crate) fn get_mut(&mut self, c: (i32, i32)) -> &mut T {
        if self.index(c).is_none() {
            self.grow_to(c);
        }
        let k = self.index(c).expect("grown to hold c");
        &mut self.data[k]
    }

    fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// The covered range `(x0, y0, width, height)` and the values row by
    /// row (`y` outer): for searches that step over the array itself.
    pub(crate) fn raw(&self) -> ((i32, i32, i32, i32), &[T]) {
        ((self.x0, self.y0, self.w, self.h), &self.data)
    }

    /// The covered range `(x0, y0, x1, y1)`, ends exclusive.
    fn bounds(&self) -> Option<(i32, i32, i32, i32)> {
        (!self.is_empty()).then_some((self.x0, self.y0, self.x0 + self.w, self.y0 + self.h))
    }

    /// Grow with a margin, so that a robot driving on grows it rarely.
    fn grow_to(&mut self, c: (i32, i32)) {
        const MARGIN: i32 = 16;
        let (x0, y0, x1, y1) = match self.bounds() {
            None => (c.0 - MARGIN, c.1 - MARGIN, c.0 + MARGIN, c.1 + MARGIN),
            Some((x0, y0, x1, y1)) => {
                let (mx, my) = (MARGIN.max(self.w / 2), MARGIN.max(self.h / 2));
                (
                    if c.0 < x0 { c.0 - mx } else { x0 },
                    if c.1 < y0 { c.1 - my } else { y0 },
                    if c.0 >= x1 { c.0 + 1 + mx } else { x1 },
                    if c.1 >= y1 { c.1 + 1 + my } else { y1 },
                )
            }
        };
        let mut grown = Dense {
            x0,
            y0,
            w: x1 - x0,
            h: y1 - y0,
            data: vec![T::default(); ((x1 - x0) * (y1 - y0)) as usize],
        };
        for j in 0..self.h {
            for i in 0..self.w {
                let v = self.data[(j * self.w + i) as usize];
                let k = grown.index((self.x0 + i, self.y0 + j)).expect("inside");
                grown.data[k] = v;
            }
        }
        *self = grown;
    }
}

#[derive(Debug, Clone)]
pub struct FloorGrid {
    headings: u8,
    step: f64,
    res: f64,
    radius: f64,
    /// (floor hits, obstacle hits) per grid cell.
    cells: Dense<(u16, u16)>,
    /// Lattice moves that were blocked (from, to).
    blocked: HashSet<((i32, i32), (i32, i32))>,
    /// Lattice nodes the robot stood on.
    visited: Dense<bool>,
    /// Frontier states reached (or given up): not goals again.
    done: HashSet<State>,
    scratch: RefCell<Scratch>,
    /// Bumped whenever anything a search reads changes: a cell's state, a
    /// visited node, a blocked move, a reached frontier.
    version: u64,
    /// Frontier searches that found nothing, at `version`.
    exhausted: RefCell<Vec<Exhausted>>,
}

/// A frontier search that found none: what it was and which states it
/// reached (all of them, none a goal but maybe its start).
#[derive(Debug, Clone)]
struct Exhausted {
    version: u64,
    /// Radius (bits), turn and move milliseconds.
    key: (u64, u64, u64),
    domain: (i32, i32, i32, i32),
    start: State,
    /// Bit per state of the domain (node-major, heading-minor).
    reached: Vec<u64>,
}

/// Searches that found nothing remembered at once (per radius and costs).
const MAX_EXHAUSTED: usize = 4;

impl FloorGrid {
    /// A grid for a lattice of `headings` and `step_m`, for a robot of
    /// `radius_m`.
    pub fn new(headings: u8, step_m: f64, radius_m: f64) -> FloorGrid {
        let mut visited = Dense::default();
        *visited.get_mut((0, 0)) = true;
        FloorGrid {
            headings,
            step: step_m,
            res: step_m * 0.5,
            radius: radius_m,
            cells: Dense::default(),
            blocked: HashSet::new(),
            visited,
            done: HashSet::new(),
            scratch: RefCell::default(),
            version: 0,
            exhausted: RefCell::default(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    fn delta(&self, heading: u8) -> (i32, i32) {
        let eighth = if self.headings == 4 {
            heading * 2
        } else {
            heading
        } % 8;
        crate::map::EIGHT[eighth as usize]
    }

    fn cell_of(&self, x: f64, y: f64) -> (i32, i32) {
        ((x / self.res).floor() as i32, (y / self.res).floor() as i32)
    }

    fn node_xy(&self, n: (i32, i32)) -> (f64, f64) {
        (n.0 as f64 * self.step, n.1 as f64 * self.step)
    }

    fn state_of(&self, c: (i32, i32)) -> CellState {
        match self.cells.get(c) {
            (f, o) if o > 0 && 2 * o as u32 >= f as u32 => CellState::Occupied,
            (f, _) if f > 0 => CellState::Free,
            _ => CellState::Unknown,
        }
    }

    /// The robot is at `pose` (after the last move).
    pub fn arrive(&mut self, pose: Pose) {
        let v = self.visited.get_mut((pose.x, pose.y));
        if !*v {
            *v = true;
            self.version += 1;
        }
    }

    /// A forward move from `from` at `heading` was blocked.
    pub fn block(&mut self, from: Pose) {
        let (dx, dy) = self.delta(from.heading);
        if self
            .blocked
            .insert(((from.x, from.y), (from.x + dx, from.y + dy)))
        {
            self.version += 1;
        }
    }

    /// Cast the floor boundary of each image column (metres along the
    /// column's bearing; 0: the floor is hidden right in front, INFINITY:
    /// open floor) from `pose` into the grid. `hfov_deg` is the camera's
    /// horizontal field of view, `blind_m` the nearest floor it sees.
    pub fn integrate(&mut self, pose: Pose, columns: &[f32], hfov_deg: f64, blind_m: f64) {
        let w = columns.len();
        if w == 0 {
            return;
        }
        let f = (w as f64 * 0.5) / (hfov_deg.to_radians() * 0.5).tan();
        let (px, py) = self.node_xy((pose.x, pose.y));
        let yaw = pose.heading as f64 * std::f64::consts::TAU / self.headings as f64;
        let mut free_cells = Vec::new();
        let mut occ_cells = Vec::new();
        for u in (0..w).step_by(COLUMN_STRIDE) {
            let a = yaw - ((u as f64 + 0.5 - w as f64 * 0.5) / f).atan();
            let (c, s) = (a.cos(), a.sin());
            let d = columns[u] as f64;
            let (free_to, occ_at) = if d.is_nan() || d <= 0.0 {
                (0.0, Some(blind_m * 0.8))
            } else if !d.is_finite() || d > RANGE {
                (RANGE, None)
            } else {
                ((d - 0.05).max(0.0), Some(d + 0.05))
            };
            let mut t = 0.0;
            let dt = self.res * 0.5;
            while t <= free_to {
                free_cells.push(self.cell_of(px + c * t, py + s * t));
                t += dt;
            }
            if let Some(o) = occ_at {
                occ_cells.push(self.cell_of(px + c * o, py + s * o));
            }
        }
        free_cells.sort_unstable();
        free_cells.dedup();
        occ_cells.sort_unstable();
        occ_cells.dedup();
        for c in free_cells {
            self.hit(c, 1, 0);
        }
        for c in occ_cells {
            self.hit(c, 0, 1);
        }
        // The robot stands here: its cell is floor.
        let c = self.cell_of(px, py);
        self.hit(c, 2, 0);
    }

    /// Count `floor` and `obstacle` hits in cell `c`; a new state for it is
    /// a new grid for the searches.
    fn hit(&mut self, c: (i32, i32), floor: u16, obstacle: u16) {
        let before = self.state_of(c);
        let e = self.cells.get_mut(c);
        e.0 = e.0.saturating_add(floor);
        e.1 = e.1.saturating_add(obstacle);
        if self.state_of(c) != before {
            self.version += 1;
        }
    }

    /// Known floor at a lattice node with no obstacle within the robot's radius.
    fn traversable(&self, n: (i32, i32), r: f64) -> bool {
        let (x, y) = self.node_xy(n);
        let c = self.cell_of(x, y);
        (self.visited.get(n) || self.state_of(c) == CellState::Free) && {
            let k = (r / self.res).ceil() as i32;
            let mut ok = true;
            'scan: for di in -k..=k {
                for dj in -k..=k {
                    let q = (c.0 + di, c.1 + dj);
                    if self.state_of(q) != CellState::Occupied {
                        continue;
                    }
                    let (qx0, qy0) = (q.0 as f64 * self.res, q.1 as f64 * self.res);
                    let dx = (qx0 - x).max(x - (qx0 + self.res)).max(0.0);
                    let dy = (qy0 - y).max(y - (qy0 + self.res)).max(0.0);
                    if (dx * dx + dy * dy).sqrt() < r {
                        ok = false;
                        break 'scan;
                    }
                }
            }
            ok
        }
    }

    /// A forward move from `pose` looks possible on the grid.
    pub fn passable_ahead(&self, pose: Pose) -> bool {
        let (dx, dy) = self.delta(pose.heading);
        let next = (pose.x + dx, pose.y + dy);
        !self.blocked.contains(&((pose.x, pose.y), next))
            && self.traversable(next, self.radius * TIGHT)
    }

    /// The state ahead of a frontier goal is still unknown.
    pub fn still_frontier(&self, goal: State) -> bool {
        let (dx, dy) = self.delta(goal.2);
        let ahead = (goal.0 + dx, goal.1 + dy);
        let (ax, ay) = self.node_xy(ahead);
        self.state_of(self.cell_of(ax, ay)) == CellState::Unknown && !self.visited.get(ahead)
    }

    /// The frontier state `goal` was reached (and looked from): what is
    /// ahead and still unknown is no floor the camera can see from there
    /// (an obstacle in its blind zone).
    pub fn done(&mut self, goal: State) {
        if self.done.insert(goal) {
            self.version += 1;
        }
        if self.still_frontier(goal) {
            let (dx, dy) = self.delta(goal.2);
            let (ax, ay) = self.node_xy((goal.0 + dx, goal.1 + dy));
            let c = self.cell_of(ax, ay);
            self.hit(c, 0, 1);
        }
    }

    /// The cheapest way (seconds: `turn_s` per rotation, `move_s` per
    /// straight step, sqrt 2 of it per diagonal) from `pose` to a frontier
    /// state; `None` when no frontier is reachable on known floor.
    pub fn plan(&self, pose: Pose, turn_s: f64, move_s: f64) -> Option<ExplorePlan> {
        self.plan_weighed(pose, turn_s, move_s, |_| 0.0, 0.0)
    }

    /// [`FloorGrid::plan`] to the frontier whose cost less its `worth`
    /// (seconds, at most `horizon_s`, of the unknown point it faces, metres
    /// in the start frame) is least. Worth nothing, it is the nearest.
    pub fn plan_weighed(
        &self,
        pose: Pose,
        turn_s: f64,
        move_s: f64,
        worth: impl Fn((f64, f64)) -> f64 + Copy,
        horizon_s: f64,
    ) -> Option<ExplorePlan> {
        let goal = |st: State| !self.done.contains(&st) && self.still_frontier(st);
        let score = |st: State| {
            let (dx, dy) = self.delta(st.2);
            worth(self.node_xy((st.0 + dx, st.1 + dy)))
        };
        let choice = Choice {
            horizon_s,
            worth: score,
        };
        self.frontier_search(pose, self.radius, turn_s, move_s, goal, choice)
            .or_else(|| {
                self.frontier_search(pose, self.radius * TIGHT, turn_s, move_s, goal, choice)
            })
    }

    /// [`FloorGrid::search`] for a frontier (`goal`: the frontier goal of
    /// [`FloorGrid::plan_weighed`], which depends on the grid alone), not
    /// run when a remembered one that found nothing reached `pose` in the
    /// same grid: every state reachable from `pose` was looked at then.
    fn frontier_search(
        &self,
        pose: Pose,
        radius: f64,
        turn_s: f64,
        move_s: f64,
        goal: impl Fn(State) -> bool + Copy,
        choice: Choice<impl Fn(State) -> f64 + Copy>,
    ) -> Option<ExplorePlan> {
        let ms = |s: f64| (s * 1000.0).round() as u64;
        let key = (radius.to_bits(), ms(turn_s), ms(move_s));
        let start: State = (pose.x, pose.y, pose.heading);
        let domain = self.node_domain();
        let known = self.exhausted.borrow().iter().any(|e| {
            e.version == self.version
                && e.key == key
                && e.domain == domain
                && state_index(domain, self.headings, start)
                    .is_some_and(|k| e.reached[k / 64] & (1 << (k % 64)) != 0)
                // Its start was never asked whether it is a goal.
                && (e.start == start || !goal(e.start))
        });
        if known {
            return None;
        }
        let (plan, complete) = self.search_full(pose, radius, turn_s, move_s, goal, choice);
        if plan.is_none() && complete {
            let t = self.scratch.borrow();
            let states = t.states(domain, self.headings);
            let mut reached = vec![0u64; states.div_ceil(64)];
            for (k, bit) in (0..states).map(|k| (k, t.best(k).is_some())) {
                if bit {
                    reached[k / 64] |= 1 << (k % 64);
                }
            }
            let mut ex = self.exhausted.borrow_mut();
            ex.retain(|e| e.version == self.version && e.key != key);
            if ex.len() >= MAX_EXHAUSTED {
                ex.remove(0);
            }
            ex.push(Exhausted {
                version: self.version,
                key,
                domain,
                start,
                reached,
            });
        }
        plan
    }

    /// The cheapest way from `pose` to a state within `reach_m` of the point
    /// `at` (metres, start frame) that faces it (within half a rotation
    /// step), other than the `tried` ones; `None` when none is reachable on
    /// known floor or `pose` is one.
    pub fn plan_to_view(
        &self,
        pose: Pose,
        at: (f64, f64),
        range_m: (f64, f64),
        tried: &HashSet<State>,
        turn_s: f64,
        move_s: f64,
    ) -> Option<ExplorePlan> {
        let here = (pose.x, pose.y, pose.heading);
        if self.faces_within(pose, at, range_m) && !tried.contains(&here) {
            return None;
        }
        let faces = |st: State| {
            !tried.contains(&st) && self.faces_within((st.0, st.1, st.2).into_pose(), at, range_m)
        };
        let nearest = Choice::nearest();
        self.search(pose, self.radius, turn_s, move_s, faces, nearest)
            .or_else(|| self.search(pose, self.radius * TIGHT, turn_s, move_s, faces, nearest))
    }

    /// Forget which frontier states were reached: true when there were any.
    pub fn reopen(&mut self) -> bool {
        let any = !self.done.is_empty();
        self.done.clear();
        if any {
            self.version += 1;
        }
        any
    }

    /// `pose` is within `reach_m` of `at` and faces it (within half a
    /// rotation step).
    pub fn faces(&self, pose: Pose, at: (f64, f64), reach_m: f64) -> bool {
        self.faces_within(pose, at, (0.0, reach_m))
    }

    /// `pose` is `range_m.0` to `range_m.1` metres from `at` and faces it
    /// (within half a rotation step).
    pub fn faces_within(&self, pose: Pose, at: (f64, f64), range_m: (f64, f64)) -> bool {
        let turn = std::f64::consts::TAU / self.headings as f64;
        let (x, y) = self.node_xy((pose.x, pose.y));
        let (dx, dy) = (at.0 - x, at.1 - y);
        let r = (dx * dx + dy * dy).sqrt();
        if r > range_m.1 || r < range_m.0 {
            return false;
        }
        let off = (dy.atan2(dx) - pose.heading as f64 * turn).rem_euclid(std::f64::consts::TAU);
        off.min(std::f64::consts::TAU - off) <= turn * 0.5 + 1e-6
    }

    /// The lattice nodes a search can reach: every node whose cell is in
    /// the grid (a node's cell is about twice its coordinates), and every
    /// visited one.
    fn node_domain(&self) -> (i32, i32, i32, i32) {
        let mut d = self.visited.bounds().unwrap_or((0, 0, 1, 1));
        if let Some((x0, y0, x1, y1)) = self.cells.bounds() {
            d = (
                d.0.min(x0.div_euclid(2) - 1),
                d.1.min(y0.div_euclid(2) - 1),
                d.2.max(x1.div_euclid(2) + 2),
                d.3.max(y1.div_euclid(2) + 2),
            );
        }
        d
    }

    fn search(
        &self,
        pose: Pose,
        radius: f64,
        turn_s: f64,
        move_s: f64,
        is_goal: impl Fn(State) -> bool + Copy,
        choice: Choice<impl Fn(State) -> f64 + Copy>,
    ) -> Option<ExplorePlan> {
        self.search_full(pose, radius, turn_s, move_s, is_goal, choice)
            .0
    }

    /// [`FloorGrid::search`], and whether it looked at every state it
    /// could reach (it was not cut at [`MAX_EXPANDED`] or by the goal's
    /// worth): the scratch tables then hold exactly those.
    fn search_full(
        &self,
        pose: Pose,
        radius: f64,
        turn_s: f64,
        move_s: f64,
        is_goal: impl Fn(State) -> bool + Copy,
        choice: Choice<impl Fn(State) -> f64 + Copy>,
    ) -> (Option<ExplorePlan>, bool) {
        let start: State = (pose.x, pose.y, pose.heading);
        let domain = Domain::new(self.node_domain(), self.headings);
        let mut tables = self.scratch.borrow_mut();
        let t = tables.begin(domain.nodes(), self.headings as usize);
        let Some(start_index) = domain.index(start) else {
            return (None, false);
        };
        t.set_best(start_index, 0, None);
        let mut heap = BinaryHeap::new();
        heap.push(Reverse((0u64, start)));
        let horizon = choice.horizon_s.max(0.0);
        // The best goal so far: (cost less worth in seconds, state, cost).
        let mut chosen: Option<(f64, State, u64)> = None;
        let mut expanded = 0usize;
        let mut complete = true;
        while let Some(Reverse((cost, st))) = heap.pop() {
            // No goal this far can be worth enough to beat the best.
            if chosen.is_some_and(|(score, _, _)| cost as f64 / 1000.0 > score + horizon) {
                complete = false;
                break;
            }
            let k = domain.index(st).expect("queued states are in the domain");
            if t.best(k).is_some_and(|b| b < cost) {
                continue;
            }
            expanded += 1;
            if expanded > MAX_EXPANDED {
                complete = false;
                break;
            }
            if st != start && is_goal(st) {
                let score = cost as f64 / 1000.0 - (choice.worth)(st).min(horizon);
                // The first found (the nearest) on a tie.
                if chosen.is_none_or(|(best, _, _)| score < best) {
                    chosen = Some((score, st, cost));
                }
                if horizon == 0.0 {
                    complete = false;
                    break;
                }
                continue;
            }
            let moves = Moves {
                radius,
                turn_ms: millis(turn_s),
                move_s,
            };
            for (to, a, c) in self.edges(st, t, domain, moves).into_iter().flatten() {
                let nc = cost + c;
                let kt = domain.index(to).expect("moves stay in the domain");
                if t.best(kt).is_none_or(|b| nc < b) {
                    t.set_best(kt, nc, Some((st, a)));
                    heap.push(Reverse((nc, to)));
                }
            }
        }
        let Some((_, goal, cost)) = chosen else {
            return (None, complete);
        };
        match trace_back(t, domain, start, goal) {
            Some(steps) => {
                let plan = ExplorePlan {
                    steps,
                    goal,
                    cost: cost as f64 / 1000.0,
                };
                (Some(plan), complete)
            }
            None => (None, false),
        }
    }

    /// The moves out of `st` and their costs (milliseconds): the two turns,
    /// and the step forward when it is not blocked and its node is
    /// traversable for `moves.radius` (`t` keeps that per node).
    fn edges(
        &self,
        st: State,
        t: &mut Scratch,
        domain: Domain,
        moves: Moves,
    ) -> [Option<(State, Action, u64)>; 3] {
        let n = self.headings;
        let (dx, dy) = self.delta(st.2);
        let next = (st.0 + dx, st.1 + dy);
        let diagonal = dx != 0 && dy != 0;
        let mut edges = [
            Some((
                (st.0, st.1, (st.2 + 1) % n),
                Action::RotateLeft,
                moves.turn_ms,
            )),
            Some((
                (st.0, st.1, (st.2 + n - 1) % n),
                Action::RotateRight,
                moves.turn_ms,
            )),
            None,
        ];
        if !self.blocked.contains(&((st.0, st.1), next))
            && domain
                .node(next)
                .is_some_and(|m| t.traversable(m, || self.traversable(next, moves.radius)))
        {
            let c = if diagonal {
                moves.move_s * std::f64::consts::SQRT_2
            } else {
                moves.move_s
            };
            edges[2] = Some(((next.0, next.1, st.2), Action::Forward, millis(c)));
        }
        edges
    }
}

/// Seconds as whole milliseconds (search costs are integers).
fn millis(s: f64) -> u64 {
    (s * 1000.0).round() as u64
}

/// What a move costs in one search and how far from obstacles it keeps.
#[derive(Debug, Clone, Copy)]
struct Moves {
    radius: f64,
    turn_ms: u64,
    /// Seconds per straight step (sqrt 2 of it per diagonal).
    move_s: f64,
}

/// The lattice nodes a search can reach (`FloorGrid::node_domain`), and
/// the index of each node and state in the scratch tables.
#[derive(Debug, Clone, Copy)]
struct Domain {
    x0: i32,
    y0: i32,
    w: i32,
    h: i32,
    headings: u8,
}

impl Domain {
    fn new((x0, y0, x1, y1): (i32, i32, i32, i32), headings: u8) -> Domain {
        Domain {
            x0,
            y0,
            w: x1 - x0,
            h: y1 - y0,
            headings,
        }
    }

    fn nodes(&self) -> usize {
        (self.w * self.h) as usize
    }

    fn node(&self, p: (i32, i32)) -> Option<usize> {
        let (i, j) = (p.0 - self.x0, p.1 - self.y0);
        (i >= 0 && j >= 0 && i < self.w && j < self.h).then(|| (j * self.w + i) as usize)
    }

    fn index(&self, st: State) -> Option<usize> {
        self.node((st.0, st.1))
            .map(|k| k * self.headings as usize + st.2 as usize)
    }
}

/// The actions from `start` to `goal` along the steps a search recorded
/// (none: the record is broken).
fn trace_back(t: &Scratch, domain: Domain, start: State, goal: State) -> Option<VecDeque<Action>> {
    let mut actions = Vec::new();
    let mut cur = goal;
    while cur != start {
        let (p, a) = domain.index(cur).and_then(|k| t.prev(k))?;
        actions.push(a);
        cur = p;
    }
    actions.reverse();
    Some(actions.into())
}

/// Which goal a search takes: the least cost less `worth` (seconds, at
/// most `horizon_s`).
#[derive(Clone, Copy)]
struct Choice<W> {
    horizon_s: f64,
    worth: W,
}

/// The index of state `st` in a search over `domain`, as the search's own.
fn state_index(domain: (i32, i32, i32, i32), headings: u8, st: State) -> Option<usize> {
    let (x0, y0, x1, y1) = domain;
    let (w, h) = (x1 - x0, y1 - y0);
    let (i, j) = (st.0 - x0, st.1 - y0);
    (i >= 0 && j >= 0 && i < w && j < h && st.2 < headings)
        .then(|| (j * w + i) as usize * headings as usize + st.2 as usize)
}

impl Choice<fn(State) -> f64> {
    fn nearest() -> Self {
        Choice {
            horizon_s: 0.0,
            worth: |_| 0.0,
        }
    }
}

/// A search's tables, kept between searches. An entry counts only when its
/// stamp is the current search's, so a new search starts without clearing
/// them (most searches end near the robot, in a much larger grid).
#[derive(Debug, Clone, Default)]
struct Scratch {
    search: u32,
    /// Per state: the stamp, the best cost, the step that reached it.
    stamp: Vec<u32>,
    best: Vec<u64>,
    prev: Vec<Option<(State, Action)>>,
    /// Per lattice node: the stamp, traversable.
    node_stamp: Vec<u32>,
    node_ok: Vec<bool>,
}

impl Scratch {
    /// Start a search over `nodes` nodes of `headings` states each.
    fn begin(&mut self, nodes: usize, headings: usize) -> &mut Scratch {
        if self.search == u32::MAX {
            *self = Scratch::default();
        }
        self.search += 1;
        let states = nodes * headings;
        if self.stamp.len() < states {
            self.stamp.resize(states, 0);
            self.best.resize(states, 0);
            self.prev.resize(states, None);
        }
        if self.node_stamp.len() < nodes {
            self.node_stamp.resize(nodes, 0);
            self.node_ok.resize(nodes, false);
        }
        self
    }

    /// How many states a search over `domain` (as [`FloorGrid::node_domain`]) has.
    fn states(&self, domain: (i32, i32, i32, i32), headings: u8) -> usize {
        let (x0, y0, x1, y1) = domain;
        ((x1 - x0) * (y1 - y0)) as usize * headings as usize
    }

    fn best(&self, k: usize) -> Option<u64> {
        (self.stamp[k] == self.search).then_some(self.best[k])
    }

    fn set_best(&mut self, k: usize, cost: u64, prev: Option<(State, Action)>) {
        self.stamp[k] = self.search;
        self.best[k] = cost;
        self.prev[k] = prev;
    }

    fn prev(&self, k: usize) -> Option<(State, Action)> {
        (self.stamp[k] == self.search)
            .then_some(self.prev[k])
            .flatten()
    }

    /// Node `k`'s traversability, computed once per search.
    fn traversable(&mut self, k: usize, compute: impl FnOnce() -> bool) -> bool {
        if self.node_stamp[k] != self.search {
            self.node_stamp[k] = self.search;
            self.node_ok[k] = compute();
        }
        self.node_ok[k]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(x: i32, y: i32, heading: u8) -> Pose {
        Pose { x, y, heading }
    }

    /// A full turn at the origin with open floor to 2 m all round.
    fn scanned() -> FloorGrid {
        let mut g = FloorGrid::new(8, 0.25, 0.2);
        for h in 0..8 {
            g.integrate(pose(0, 0, h), &[2.0; 80], 70.0, 0.7);
        }
        g
    }

    #[test]
    fn a_dense_grid_keeps_what_it_holds_when_it_grows() {
        let mut d: Dense<u32> = Dense::default();
        let points = [(0, 0), (-40, 3), (100, -70), (5, 200), (-300, -300)];
        for (k, &c) in points.iter().enumerate() {
            *d.get_mut(c) = k as u32 + 1;
            for (m, &q) in points[..=k].iter().enumerate() {
                assert_eq!(d.get(q), m as u32 + 1, "{q:?} after writing {c:?}");
            }
        }
        assert_eq!(d.get((1, 1)), 0);
        assert_eq!(d.get((i32::MAX, i32::MIN)), 0);
    }

    #[test]
    fn a_search_after_the_grid_grew_plans_as_before() {
        let mut g = scanned();
        let before = g.plan(pose(0, 0, 0), 0.5, 0.5).unwrap();
        // Floor seen far away grows the grid; the plan near the robot is
        // the same, and the scratch tables of the first search do not leak
        // into the second.
        g.integrate(pose(60, -60, 3), &[2.0; 80], 70.0, 0.7);
        assert_eq!(g.plan(pose(0, 0, 0), 0.5, 0.5), Some(before));
    }

    #[test]
    fn the_nearest_unseen_floor_is_at_the_edge_of_what_was_seen() {
        let g = scanned();
        let p = g.plan(pose(0, 0, 0), 0.5, 0.5).expect("a frontier");
        let forwards = p.steps.iter().filter(|a| **a == Action::Forward).count();
        // 2 m of known floor: about 7 steps of 0.25 m before the unknown.
        assert!(forwards >= 6, "{:?}", p.steps);
        assert!(g.still_frontier(p.goal));
    }

    #[test]
    fn a_frontier_worth_more_is_taken_over_a_nearer_one() {
        let g = scanned();
        let nearest = g.plan(pose(0, 0, 0), 0.5, 0.5).unwrap();
        let (gx, gy) = (nearest.goal.0 as f64, nearest.goal.1 as f64);
        // Worth nothing: the nearest, whatever the horizon.
        assert_eq!(
            g.plan_weighed(pose(0, 0, 0), 0.5, 0.5, |_| 0.0, 30.0),
            Some(nearest.clone())
        );
        // Unseen floor on the other side is worth 10 s: taken over the
        // nearer one.
        let other =
            move |w: f64| move |at: (f64, f64)| if at.0 * gx + at.1 * gy < 0.0 { w } else { 0.0 };
        let p = g
            .plan_weighed(pose(0, 0, 0), 0.5, 0.5, other(10.0), 10.0)
            .unwrap();
        assert!(
            (p.goal.0 as f64 * gx + p.goal.1 as f64 * gy) < 0.0 && p.cost > nearest.cost,
            "{p:?} against {nearest:?}"
        );
        // Worth less than the detour: the nearest still.
        let p = g
            .plan_weighed(pose(0, 0, 0), 0.5, 0.5, other(0.2), 0.2)
            .unwrap();
        assert_eq!(p, nearest);
    }

    /// The same grid with no search remembered.
    fn forgetful(g: &FloorGrid) -> FloorGrid {
        let f = g.clone();
        f.exhausted.borrow_mut().clear();
        f
    }

    #[test]
    fn a_remembered_fruitless_search_answers_as_a_new_search_would() {
        let mut g = scanned();
        // Reach every frontier until none is left.
        let mut reached = 0;
        while let Some(p) = g.plan(pose(0, 0, 0), 0.5, 0.5) {
            g.done(p.goal);
            reached += 1;
            assert!(reached < 10_000, "frontiers do not run out");
        }
        assert!(reached > 0);
        assert!(
            !g.exhausted.borrow().is_empty(),
            "the fruitless search is kept"
        );
        // From every state it reached, and others: what a new search says.
        for x in -3..=3 {
            for y in -3..=3 {
                for h in 0..8 {
                    let at = pose(x, y, h);
                    assert_eq!(
                        g.plan_weighed(at, 0.5, 0.5, |_| 0.0, 0.0),
                        forgetful(&g).plan_weighed(at, 0.5, 0.5, |_| 0.0, 0.0),
                        "{at:?}"
                    );
                }
            }
        }
        // New floor seen: the grid changed, the search runs again.
        let version = g.version;
        g.integrate(pose(0, 0, 0), &[f32::INFINITY; 80], 70.0, 0.7);
        assert!(g.version > version);
        for h in 0..8 {
            assert_eq!(
                g.plan(pose(0, 0, h), 0.5, 0.5),
                forgetful(&g).plan(pose(0, 0, h), 0.5, 0.5)
            );
        }
        // Reopened frontiers are goals again.
        while let Some(p) = g.plan(pose(0, 0, 0), 0.5, 0.5) {
            g.done(p.goal);
        }
        assert!(g.reopen());
        assert_eq!(
            g.plan(pose(0, 0, 0), 0.5, 0.5),
            forgetful(&g).plan(pose(0, 0, 0), 0.5, 0.5)
        );
    }

    #[test]
    fn a_blocked_move_is_not_planned_through() {
        let mut g = scanned();
        let free = g.plan(pose(0, 0, 0), 0.5, 0.5).unwrap();
        assert_eq!(free.steps.front(), Some(&Action::Forward));
        g.block(pose(0, 0, 0));
        assert!(!g.passable_ahead(pose(0, 0, 0)));
        let p = g.plan(pose(0, 0, 0), 0.5, 0.5).unwrap();
        assert_ne!(p.steps.front(), Some(&Action::Forward));
    }

    #[test]
    fn a_view_of_a_point_faces_it_from_near() {
        let g = scanned();
        let at = (1.5, 0.0);
        let p = g
            .plan_to_view(pose(0, 0, 4), at, (0.0, 1.0), &HashSet::new(), 0.5, 0.5)
            .expect("a way to a view");
        let goal = p.goal;
        assert!(g.faces(pose(goal.0, goal.1, goal.2), at, 1.0));
        // Already facing it from near: no way needed.
        assert!(g
            .plan_to_view(pose(3, 0, 0), at, (0.0, 1.0), &HashSet::new(), 0.5, 0.5)
            .is_none());
    }
}
