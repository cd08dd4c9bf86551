//! The floor grid: the geometric half of the GeoSem map at a finer scale.
//! Every image column's floor boundary (the free-space estimator's
//! per-column reading) is cast as a ray into an occupancy grid in the start
//! frame: floor up to the boundary, an obstacle at it. From the grid the
//! engine answers "where is the nearest place not seen yet, and how do I get
//! there": a cheapest path over (lattice location, heading) states in
//! seconds of turning and driving to a state facing unknown floor (a
//! frontier, Yamauchi 1997). The rules decide whether to take it.

use crate::types::{Action, Pose};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap, HashSet, VecDeque};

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

#[derive(Debug, Clone)]
pub struct FloorGrid {
    headings: u8,
    step: f64,
    res: f64,
    radius: f64,
    /// (floor hits, obstacle hits) per grid cell.
    cells: HashMap<(i32, i32), (u16, u16)>,
    /// Lattice moves that were blocked (from, to).
    blocked: HashSet<((i32, i32), (i32, i32))>,
    visited: HashSet<(i32, i32)>,
    /// Frontier states reached (or given up): not goals again.
    done: HashSet<State>,
}

impl FloorGrid {
    /// A grid for a lattice of `headings` and `step_m`, for a robot of
    /// `radius_m`.
    pub fn new(headings: u8, step_m: f64, radius_m: f64) -> FloorGrid {
        let mut visited = HashSet::new();
        visited.insert((0, 0));
        FloorGrid {
            headings,
            step: step_m,
            res: step_m * 0.5,
            radius: radius_m,
            cells: HashMap::new(),
            blocked: HashSet::new(),
            visited,
            done: HashSet::new(),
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
        match self.cells.get(&c) {
            None => CellState::Unknown,
            Some(&(f, o)) if o > 0 && 2 * o as u32 >= f as u32 => CellState::Occupied,
            Some(&(f, _)) if f > 0 => CellState::Free,
            Some(_) => CellState::Unknown,
        }
    }

    /// The robot is at `pose` (after the last move).
    pub fn arrive(&mut self, pose: Pose) {
        self.visited.insert((pose.x, pose.y));
    }

    /// A forward move from `from` at `heading` was blocked.
    pub fn block(&mut self, from: Pose) {
        let (dx, dy) = self.delta(from.heading);
        self.blocked
            .insert(((from.x, from.y), (from.x + dx, from.y + dy)));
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
            let e = self.cells.entry(c).or_insert((0, 0));
            e.0 = e.0.saturating_add(1);
        }
        for c in occ_cells {
            let e = self.cells.entry(c).or_insert((0, 0));
            e.1 = e.1.saturating_add(1);
        }
        // The robot stands here: its cell is floor.
        let c = self.cell_of(px, py);
        let e = self.cells.entry(c).or_insert((0, 0));
        e.0 = e.0.saturating_add(2);
    }

    /// Known floor at a lattice node with no obstacle within the robot's radius.
    fn traversable(&self, n: (i32, i32), r: f64, cache: &mut HashMap<(i32, i32), bool>) -> bool {
        if let Some(&t) = cache.get(&n) {
            return t;
        }
        let (x, y) = self.node_xy(n);
        let c = self.cell_of(x, y);
        let t = (self.visited.contains(&n) || self.state_of(c) == CellState::Free) && {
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
        };
        cache.insert(n, t);
        t
    }

    /// A forward move from `pose` looks possible on the grid.
    pub fn passable_ahead(&self, pose: Pose) -> bool {
        let (dx, dy) = self.delta(pose.heading);
        let next = (pose.x + dx, pose.y + dy);
        !self.blocked.contains(&((pose.x, pose.y), next))
            && self.traversable(next, self.radius * TIGHT, &mut HashMap::new())
    }

    /// The state ahead of a frontier goal is still unknown.
    pub fn still_frontier(&self, goal: State) -> bool {
        let (dx, dy) = self.delta(goal.2);
        let ahead = (goal.0 + dx, goal.1 + dy);
        let (ax, ay) = self.node_xy(ahead);
        self.state_of(self.cell_of(ax, ay)) == CellState::Unknown && !self.visited.contains(&ahead)
    }

    /// The frontier state `goal` was reached (and looked from): what is
    /// ahead and still unknown is no floor the camera can see from there
    /// (an obstacle in its blind zone).
    pub fn done(&mut self, goal: State) {
        self.done.insert(goal);
        if self.still_frontier(goal) {
            let (dx, dy) = self.delta(goal.2);
            let (ax, ay) = self.node_xy((goal.0 + dx, goal.1 + dy));
            let c = self.cell_of(ax, ay);
            let e = self.cells.entry(c).or_insert((0, 0));
            e.1 = e.1.saturating_add(1);
        }
    }

    /// The cheapest way (seconds: `turn_s` per rotation, `move_s` per
    /// straight step, sqrt 2 of it per diagonal) from `pose` to a frontier
    /// state; `None` when no frontier is reachable on known floor.
    pub fn plan(&self, pose: Pose, turn_s: f64, move_s: f64) -> Option<ExplorePlan> {
        let goal = |st: State| !self.done.contains(&st) && self.still_frontier(st);
        self.search(pose, self.radius, turn_s, move_s, goal)
            .or_else(|| self.search(pose, self.radius * TIGHT, turn_s, move_s, goal))
    }

    /// The cheapest way from `pose` to a state within `reach_m` of the point
    /// `at` (metres, start frame) that faces it (within half a rotation
    /// step), other than the `tried` ones; `None` when none is reachable on
    /// known floor or `pose` is one.
    pub fn plan_to_view(
        &self,
        pose: Pose,
        at: (f64, f64),
        reach_m: f64,
        tried: &HashSet<State>,
        turn_s: f64,
        move_s: f64,
    ) -> Option<ExplorePlan> {
        let here = (pose.x, pose.y, pose.heading);
        if self.faces(pose, at, reach_m) && !tried.contains(&here) {
            return None;
        }
        let faces = |st: State| {
            !tried.contains(&st) && self.faces((st.0, st.1, st.2).into_pose(), at, reach_m)
        };
        self.search(pose, self.radius, turn_s, move_s, faces)
            .or_else(|| self.search(pose, self.radius * TIGHT, turn_s, move_s, faces))
    }

    /// Forget which frontier states were reached: true when there were any.
    pub fn reopen(&mut self) -> bool {
        let any = !self.done.is_empty();
        self.done.clear();
        any
    }

    /// `pose` is within `reach_m` of `at` and faces it (within half a
    /// rotation step).
    pub fn faces(&self, pose: Pose, at: (f64, f64), reach_m: f64) -> bool {
        let turn = std::f64::consts::TAU / self.headings as f64;
        let (x, y) = self.node_xy((pose.x, pose.y));
        let (dx, dy) = (at.0 - x, at.1 - y);
        if (dx * dx + dy * dy).sqrt() > reach_m {
            return false;
        }
        let off = (dy.atan2(dx) - pose.heading as f64 * turn).rem_euclid(std::f64::consts::TAU);
        off.min(std::f64::consts::TAU - off) <= turn * 0.5 + 1e-6
    }

    fn search(
        &self,
        pose: Pose,
        radius: f64,
        turn_s: f64,
        move_s: f64,
        is_goal: impl Fn(State) -> bool + Copy,
    ) -> Option<ExplorePlan> {
        let n = self.headings;
        let start: State = (pose.x, pose.y, pose.heading);
        let mut cache = HashMap::new();
        let mut best: HashMap<State, u64> = HashMap::new();
        let mut prev: HashMap<State, (State, Action)> = HashMap::new();
        let mut heap = BinaryHeap::new();
        best.insert(start, 0);
        heap.push(Reverse((0u64, start)));
        let ms = |s: f64| (s * 1000.0).round() as u64;
        let mut found = None;
        let mut expanded = 0usize;
        while let Some(Reverse((cost, st))) = heap.pop() {
            if best.get(&st).is_some_and(|&b| b < cost) {
                continue;
            }
            expanded += 1;
            if expanded > MAX_EXPANDED {
                break;
            }
            if st != start && is_goal(st) {
                found = Some((st, cost));
                break;
            }
            let (dx, dy) = self.delta(st.2);
            let next = (st.0 + dx, st.1 + dy);
            let diagonal = dx != 0 && dy != 0;
            let mut edges = vec![
                ((st.0, st.1, (st.2 + 1) % n), Action::RotateLeft, ms(turn_s)),
                (
                    (st.0, st.1, (st.2 + n - 1) % n),
                    Action::RotateRight,
                    ms(turn_s),
                ),
            ];
            if !self.blocked.contains(&((st.0, st.1), next))
                && self.traversable(next, radius, &mut cache)
            {
                let c = if diagonal {
                    move_s * std::f64::consts::SQRT_2
                } else {
                    move_s
                };
                edges.push(((next.0, next.1, st.2), Action::Forward, ms(c)));
            }
            for (to, a, c) in edges {
                let nc = cost + c;
                if best.get(&to).is_none_or(|&b| nc < b) {
                    best.insert(to, nc);
                    prev.insert(to, (st, a));
                    heap.push(Reverse((nc, to)));
                }
            }
        }
        let (goal, cost) = found?;
        let mut actions = Vec::new();
        let mut cur = goal;
        while cur != start {
            let &(p, a) = prev.get(&cur)?;
            actions.push(a);
            cur = p;
        }
        actions.reverse();
        Some(ExplorePlan {
            steps: actions.into(),
            goal,
            cost: cost as f64 / 1000.0,
        })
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
    fn the_nearest_unseen_floor_is_at_the_edge_of_what_was_seen() {
        let g = scanned();
        let p = g.plan(pose(0, 0, 0), 0.5, 0.5).expect("a frontier");
        let forwards = p.steps.iter().filter(|a| **a == Action::Forward).count();
        // 2 m of known floor: about 7 steps of 0.25 m before the unknown.
        assert!(forwards >= 6, "{:?}", p.steps);
        assert!(g.still_frontier(p.goal));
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
            .plan_to_view(pose(0, 0, 4), at, 1.0, &HashSet::new(), 0.5, 0.5)
            .expect("a way to a view");
        let goal = p.goal;
        assert!(g.faces(pose(goal.0, goal.1, goal.2), at, 1.0));
        // Already facing it from near: no way needed.
        assert!(g
            .plan_to_view(pose(3, 0, 0), at, 1.0, &HashSet::new(), 0.5, 0.5)
            .is_none());
    }
}
