//! The planner: the floor grid of the floor seen so far, the way to the
//! unseen floor most worth seeing (frontiers weighed by what was seen near
//! them), the way to a view of the target's believed place, and the
//! travelled-graph distances the backtrack candidates are measured by.

use crate::camera::Camera;
use crate::facts::AreaDetection;
use crate::grid::{ExplorePlan, FloorGrid, State};
use crate::map::{Distances, GeoSemMap};
use crate::policy::F;
use crate::types::{Action, Pose};
use std::cell::{Ref, RefCell};
use std::collections::{HashMap, HashSet};

/// Things worth going to are marked on a grid of this cell (metres), up
/// to this many marks, when seen within this range (metres).
const WORTH_CELL_M: f64 = 0.5;
const MAX_WORTH_MARKS: usize = 2000;
const WORTH_RANGE_M: f64 = 6.0;
/// How far behind the floor boundary of its column a thing seen above it is
/// marked at most (metres): the depth of a table or a shelf.
const WORTH_BEHIND_M: f64 = 1.0;
/// Unseen floor within this distance (metres) of a mark shares its worth,
/// the more the nearer.
const WORTH_REACH_M: f64 = 3.0;

/// A frontier the map offers a backtrack to: location, heading, score.
pub(crate) type Frontier = ((i32, i32), u8, f64);
/// A `backtrack_candidate` fact: x, y, heading, score, path length.
pub(crate) type BacktrackCandidate = (i64, i64, i64, f64, i64);

/// The way to unseen floor being followed.
#[derive(Debug, Clone, PartialEq)]
struct Exploring {
    plan: ExplorePlan,
    /// The state its next step starts from (a plan not followed is
    /// replanned).
    from: State,
}

/// How much each class seen at one decision is worth going to (Algorithm
/// 1's order): the target always; in a zone of low relation to the target
/// the passages out; elsewhere the objects related to the target, by RP.
pub(crate) struct Worth<'a> {
    pub targets: Vec<&'a str>,
    pub passages: Vec<&'a str>,
    /// Furniture that stands on the floor (marked at its column's floor
    /// boundary, as passages are).
    pub obstacles: Vec<&'a str>,
    pub low_zone: bool,
    pub rp: HashMap<&'a str, f64>,
}

impl Worth<'_> {
    fn of(&self, class: &str) -> f64 {
        if self.targets.contains(&class) {
            1.0
        } else if self.low_zone {
            if self.passages.contains(&class) {
                1.0
            } else {
                0.0
            }
        } else {
            self.rp.get(class).copied().unwrap_or(0.0)
        }
    }

    fn stands_on_floor(&self, class: &str) -> bool {
        self.obstacles.contains(&class) || self.passages.contains(&class)
    }
}

/// Where things worth going to were seen (metres, start frame, on a
/// `WORTH_CELL_M` grid) and their worth in 0..1: unseen floor near them is
/// explored first (`frontier_worth_s`).
#[derive(Debug, Default)]
struct WorthMarks {
    marks: HashMap<(i32, i32), f64>,
}

impl WorthMarks {
    /// The best mark's worth: no frontier is worth more.
    fn best(&self) -> f64 {
        self.marks.values().copied().fold(0.0, f64::max)
    }

    /// The worth (0..1) unseen floor at `at` shares from the marks within
    /// reach: all of them when they are few, else the cells around `at` (a
    /// search weighs hundreds of frontiers).
    fn near(&self, at: (f64, f64)) -> f64 {
        let share = |(i, j): (i32, i32), v: f64| {
            let (x, y) = (i as f64 * WORTH_CELL_M, j as f64 * WORTH_CELL_M);
            v * (1.0 - (x - at.0).hypot(y - at.1) / WORTH_REACH_M).max(0.0)
        };
        let k = (WORTH_REACH_M / WORTH_CELL_M).ceil() as i32;
        if self.marks.len() <= ((2 * k + 1) * (2 * k + 1)) as usize {
            self.marks
                .iter()
                .map(|(&c, &v)| share(c, v))
                .fold(0.0, f64::max)
        } else {
            let (ci, cj) = (
                (at.0 / WORTH_CELL_M).round() as i32,
                (at.1 / WORTH_CELL_M).round() as i32,
            );
            (-k..=k)
                .flat_map(|di| (-k..=k).map(move |dj| (ci + di, cj + dj)))
                .filter_map(|c| self.marks.get(&c).map(|&v| share(c, v)))
                .fold(0.0, f64::max)
        }
    }

    /// Mark `w` at `at` (metres), keeping the best worth of a cell.
    fn mark(&mut self, at: (f64, f64), w: f64) {
        let cell = (
            (at.0 / WORTH_CELL_M).round() as i32,
            (at.1 / WORTH_CELL_M).round() as i32,
        );
        let e = self.marks.entry(cell).or_insert(0.0);
        *e = e.max(w);
    }
}

/// Where a travelled-graph search started: location and link count.
type SearchKey = (i32, i32, usize);

/// A travelled-graph search and where it started.
#[derive(Debug)]
struct Search {
    key: SearchKey,
    distances: Distances,
}

/// The travelled-graph search from the current location, kept while the
/// robot neither moves nor records a move, and run only as far as a
/// decision needs.
#[derive(Debug, Default)]
pub(crate) struct TravelledDistances {
    cache: RefCell<Option<Search>>,
}

impl TravelledDistances {
    /// Path lengths from here over `map`'s travelled graph, reaching at
    /// least `until` (every reachable location: `None`). A search stopped
    /// early is continued: they change only when the robot moves or a new
    /// move is recorded, not on turns.
    pub(crate) fn lengths(
        &self,
        map: &GeoSemMap,
        until: Option<&[(i32, i32)]>,
    ) -> Ref<'_, Distances> {
        let p = map.pose();
        let key = (p.x, p.y, map.link_count());
        {
            let mut cache = self.cache.borrow_mut();
            let fits =
                matches!(&*cache, Some(s) if s.key == key && map.distances_fit(&s.distances));
            if !fits {
                *cache = Some(Search {
                    key,
                    distances: map.start_distances(),
                });
            }
            if let Some(s) = cache.as_mut() {
                map.extend_distances(&mut s.distances, until);
            }
        }
        Ref::map(self.cache.borrow(), |c| {
            &c.as_ref().expect("filled above").distances
        })
    }
}

/// The floor grid and the ways planned over it.
pub(crate) struct Planner {
    /// Free floor seen so far, from the per-column floor boundary.
    grid: FloorGrid,
    explore: Option<Exploring>,
    /// The way to a view of the target's believed place.
    approach: Option<ExplorePlan>,
    worth: WorthMarks,
    distances: TravelledDistances,
}

impl Planner {
    pub(crate) fn new(grid: FloorGrid) -> Planner {
        Planner {
            grid,
            explore: None,
            approach: None,
            worth: WorthMarks::default(),
            distances: TravelledDistances::default(),
        }
    }

    pub(crate) fn grid(&self) -> &FloorGrid {
        &self.grid
    }

    pub(crate) fn distances(&self) -> &TravelledDistances {
        &self.distances
    }

    /// A step forward from `from` was blocked: the grid keeps it, and the
    /// way to unseen floor is planned anew.
    pub(crate) fn blocked(&mut self, from: Pose) {
        self.grid.block(from);
        self.explore = None;
    }

    /// The robot is somewhere else than it was dead-reckoned to be.
    pub(crate) fn relocated(&mut self) {
        self.explore = None;
    }

    /// The robot is at `pose` and sees the free floor `floor` per image
    /// column ([`FloorGrid::integrate`]).
    pub(crate) fn arrive(&mut self, pose: Pose, floor: &[f32], hfov_deg: f64, blind_m: f64) {
        self.grid.arrive(pose);
        self.grid.integrate(pose, floor, hfov_deg, blind_m);
    }

    /// Keep the way to unseen floor current: a new one when the robot left
    /// it, reached its goal, the goal is seen now, or the next step looks
    /// blocked. False when no floor was seen yet (no ways at all).
    pub(crate) fn update_explore(
        &mut self,
        pose: Pose,
        worth_s: f64,
        turn_s: f64,
        move_s: f64,
    ) -> bool {
        if self.grid.is_empty() {
            self.explore = None;
            return false;
        }
        let here: State = (pose.x, pose.y, pose.heading);
        // Worth at most the best mark's: the search stops the sooner.
        let horizon = worth_s * self.worth.best();
        let marks = &self.worth;
        let worth = |at: (f64, f64)| marks.near(at) * worth_s;
        let valid = match &self.explore {
            Some(e) if e.from == here => {
                if e.plan.goal == here {
                    self.grid.done(e.plan.goal);
                    false
                } else if !self.grid.still_frontier(e.plan.goal) {
                    false
                } else {
                    match e.plan.steps.front() {
                        Some(Action::Forward) => self.grid.passable_ahead(pose),
                        Some(_) => true,
                        None => false,
                    }
                }
            }
            _ => false,
        };
        let plan = |grid: &FloorGrid| {
            grid.plan_weighed(pose, turn_s, move_s, worth, horizon)
                .map(|plan| Exploring { plan, from: here })
        };
        if !valid {
            self.explore = plan(&self.grid);
        }
        if self.explore.is_none() && self.grid.reopen() {
            // Every frontier tried: the ones reached and left unknown again.
            self.explore = plan(&self.grid);
        }
        true
    }

    /// Plan the way to a view of `target` (none: no target) from `range`
    /// metres, not from the views `tried`; false when there is none.
    pub(crate) fn plan_approach(
        &mut self,
        pose: Pose,
        target: Option<(f64, f64)>,
        range: (f64, f64),
        tried: &HashSet<State>,
        turn_s: f64,
        move_s: f64,
    ) -> bool {
        self.approach = target.and_then(|at| {
            self.grid
                .plan_to_view(pose, at, range, tried, turn_s, move_s)
        });
        self.approach.is_some()
    }

    /// The decision chose `action`: when it is the next step of the way to
    /// unseen floor, that step is taken.
    pub(crate) fn follow(&mut self, action: Action, map: &GeoSemMap) {
        let follows = self
            .explore
            .as_ref()
            .and_then(|e| (e.plan.steps.front() == Some(&action)).then_some(e.from));
        if let Some(from) = follows {
            let next = next_state(map, from, action);
            if let Some(e) = &mut self.explore {
                e.plan.steps.pop_front();
                e.from = next;
            }
        }
    }

    /// The `explore` fact: the next step to unseen floor and the seconds
    /// the whole way takes.
    pub(crate) fn explore_fact(&self) -> Option<(String, f64)> {
        let plan = &self.explore.as_ref()?.plan;
        plan.steps
            .front()
            .map(|a| (a.name().to_string(), plan.cost))
    }

    /// The `approach` fact: the next step to a view of the target and the
    /// seconds the way takes.
    pub(crate) fn approach_fact(&self) -> Option<(String, f64)> {
        let plan = self.approach.as_ref()?;
        plan.steps
            .front()
            .map(|a| (a.name().to_string(), plan.cost))
    }

    /// Mark where the things in view worth going to are: along the box
    /// centre's bearing from `camera`, at its estimated distance, else at
    /// the floor boundary of its column (furniture and doors stand on the
    /// floor). `worth` is asked only when marks are taken.
    pub(crate) fn remember_worth<'a>(
        &mut self,
        detections: &[AreaDetection],
        floor: &[f32],
        camera: &Camera,
        worth: impl FnOnce() -> Worth<'a>,
    ) {
        if self.worth.marks.len() >= MAX_WORTH_MARKS || floor.is_empty() {
            return;
        }
        let worth = worth();
        let mut marks = Vec::new();
        for d in detections {
            let w = worth.of(&d.class) * d.confidence;
            let Some(x) = d.x.filter(|_| w > 0.0) else {
                continue;
            };
            let col = ((x * floor.len() as f64) as usize).min(floor.len() - 1);
            let on_floor = Some(floor[col] as f64).filter(|r| r.is_finite() && *r > 0.0);
            // Furniture and doors stand on the floor: the floor boundary of
            // their column is where they are, and with the floor hidden
            // nothing says (their boxes are cut by the view and hidden by
            // what stands in front too often for a size to). Anything else
            // seen above the floor boundary is held by what ends the floor
            // there (a table, a shelf, a wall): at its size's distance, but
            // not nearer than that boundary nor far behind it.
            let r = if worth.stands_on_floor(&d.class) {
                on_floor
            } else {
                match (d.distance, on_floor) {
                    (Some(s), Some(f)) => Some(s.clamp(f, f + WORTH_BEHIND_M)),
                    (s, f) => s.or(f),
                }
            };
            let Some(r) = r.filter(|r| r.is_finite() && *r <= WORTH_RANGE_M) else {
                continue;
            };
            marks.push((camera.point_at(x, r), w));
        }
        for (at, w) in marks {
            self.worth.mark(at, w);
        }
    }

    /// The backtrack candidates the rules can choose among: the reachable
    /// frontier pairs of the best score (`best_backtrack` takes the best
    /// score, the executor the nearest of those), each with its path
    /// length. The search runs only as far as the best reachable ones; the
    /// rest of the frontier would be given to the rules and never chosen.
    pub(crate) fn best_backtrack_candidates(
        &self,
        map: &GeoSemMap,
        frontier: &[Frontier],
    ) -> Vec<BacktrackCandidate> {
        // Best score first, in the rules' own order on scores (`max` over
        // F); the sort is stable, so each tier keeps the frontier's order.
        let mut by_score: Vec<_> = frontier.iter().collect();
        by_score.sort_by_key(|c| std::cmp::Reverse(F(c.2)));
        for tier in by_score.chunk_by(|a, b| F(a.2) == F(b.2)) {
            let places: Vec<(i32, i32)> = tier.iter().map(|c| c.0).collect();
            let dist = self.distances.lengths(map, Some(&places));
            let reachable: Vec<_> = tier
                .iter()
                .filter_map(|&&(at, h, s)| {
                    let len = dist.get(at)? as i64;
                    Some((at.0 as i64, at.1 as i64, h as i64, s, len))
                })
                .collect();
            if !reachable.is_empty() {
                return reachable;
            }
        }
        Vec::new()
    }
}

/// The state after `action` from `at` on `map`'s lattice.
fn next_state(map: &GeoSemMap, at: State, action: Action) -> State {
    let n = map.headings();
    match action {
        Action::RotateLeft => (at.0, at.1, (at.2 + 1) % n),
        Action::RotateRight => (at.0, at.1, (at.2 + n - 1) % n),
        Action::Forward => {
            let (dx, dy) = map.delta(at.2);
            (at.0 + dx, at.1 + dy, at.2)
        }
        _ => at,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::types::Outcome;

    fn planner() -> Planner {
        Planner::new(FloorGrid::new(8, 0.25, 0.2))
    }

    fn camera() -> Camera {
        Camera::at(&GeoSemMap::new(8, 0.25), 70.0)
    }

    fn ahead(class: &str, distance: Option<f64>) -> AreaDetection {
        AreaDetection {
            class: class.into(),
            confidence: 1.0,
            area: "middle".into(),
            x: Some(0.5),
            novelty: None,
            distance,
            track: None,
            at_top: false,
        }
    }

    /// Table (furniture) and Door (a passage) stand on the floor; Cup is
    /// related to the target by 0.8, Table by 0.6.
    fn worth(low_zone: bool) -> Worth<'static> {
        Worth {
            targets: vec!["Mug"],
            passages: vec!["Door"],
            obstacles: vec!["Table"],
            low_zone,
            rp: [("Cup", 0.8), ("Table", 0.6)].into_iter().collect(),
        }
    }

    fn marks(p: &Planner) -> Vec<((i32, i32), f64)> {
        let mut m: Vec<_> = p.worth.marks.iter().map(|(&c, &w)| (c, w)).collect();
        m.sort_by_key(|e| e.0);
        m
    }

    #[test]
    fn furniture_is_marked_on_the_floor_boundary_of_its_column() {
        let mut p = planner();
        let floor = vec![2.0f32; 16];
        // Its box size says 5 m; the floor ends at 2 m in its column.
        let dets = [ahead("Table", Some(5.0))];
        p.remember_worth(&dets, &floor, &camera(), || worth(false));
        assert_eq!(marks(&p), vec![((4, 0), 0.6)]);
    }

    #[test]
    fn a_thing_above_the_floor_boundary_is_marked_at_most_a_metre_behind_it() {
        let mut p = planner();
        let floor = vec![2.0f32; 16];
        p.remember_worth(&[ahead("Cup", Some(5.0))], &floor, &camera(), || {
            worth(false)
        });
        p.remember_worth(&[ahead("Cup", Some(1.0))], &floor, &camera(), || {
            worth(false)
        });
        // 3 m (2 m + 1 m behind) and 2 m (not nearer than the floor's end).
        assert_eq!(marks(&p), vec![((4, 0), 0.8), ((6, 0), 0.8)]);
    }

    #[test]
    fn nothing_is_marked_when_the_floor_is_not_seen() {
        let mut p = planner();
        let asked = std::cell::Cell::new(false);
        p.remember_worth(&[ahead("Cup", Some(1.0))], &[], &camera(), || {
            asked.set(true);
            worth(false)
        });
        assert!(p.worth.marks.is_empty());
        assert!(!asked.get(), "the worth is not asked for");
    }

    #[test]
    fn nothing_is_marked_beyond_the_range_or_with_no_worth() {
        let mut p = planner();
        let far = vec![f32::INFINITY; 16];
        p.remember_worth(&[ahead("Cup", Some(7.0))], &far, &camera(), || worth(false));
        p.remember_worth(&[ahead("Chair", Some(1.0))], &far, &camera(), || {
            worth(false)
        });
        assert!(p.worth.marks.is_empty());
    }

    #[test]
    fn in_a_zone_of_low_relation_the_passages_out_are_worth_going_to() {
        let mut p = planner();
        let floor = vec![1.0f32; 16];
        let dets = [ahead("Cup", Some(1.0)), ahead("Door", None)];
        p.remember_worth(&dets, &floor, &camera(), || worth(true));
        assert_eq!(marks(&p), vec![((2, 0), 1.0)]);
        assert_eq!(worth(true).of("Mug"), 1.0, "the target always is");
    }

    #[test]
    fn unseen_floor_near_a_mark_shares_its_worth_the_more_the_nearer() {
        let mut m = WorthMarks::default();
        m.mark((2.0, 0.0), 0.8);
        m.mark((2.1, 0.1), 0.5);
        assert_eq!(m.best(), 0.8, "a cell keeps its best");
        assert!((m.near((2.0, 0.0)) - 0.8).abs() < 1e-12);
        assert!((m.near((3.5, 0.0)) - 0.4).abs() < 1e-12);
        assert_eq!(m.near((5.5, 0.0)), 0.0);
    }

    #[test]
    fn many_marks_are_read_around_the_point_alone_with_the_same_worth() {
        let mut m = WorthMarks::default();
        for i in 0..40 {
            for j in 0..40 {
                m.mark((i as f64 * 0.5, j as f64 * 0.5), 0.1);
            }
        }
        m.mark((3.0, 3.0), 0.9);
        assert!(m.marks.len() > 13 * 13);
        assert!((m.near((3.0, 4.5)) - 0.9 * 0.5).abs() < 1e-12);
    }

    #[test]
    fn no_floor_seen_means_no_ways() {
        let mut p = planner();
        let pose = GeoSemMap::new(8, 0.25).pose();
        assert!(!p.update_explore(pose, 0.0, 0.5, 0.5));
        assert_eq!(p.explore_fact(), None);
        assert!(!p.plan_approach(pose, None, (0.0, 1.0), &HashSet::new(), 0.5, 0.5));
        assert_eq!(p.approach_fact(), None);
    }

    #[test]
    fn the_way_to_unseen_floor_is_followed_step_by_step() {
        let mut p = planner();
        let map = GeoSemMap::new(8, 0.25);
        let pose = map.pose();
        // Open floor 1 m ahead across the view.
        p.arrive(pose, &[1.0; 32], 70.0, 0.3);
        assert!(p.update_explore(pose, 0.0, 0.5, 0.5));
        let first = p.explore.clone().expect("a way to unseen floor");
        let step = *first.plan.steps.front().unwrap();
        assert_eq!(
            p.explore_fact(),
            Some((step.name().to_string(), first.plan.cost))
        );
        p.follow(step, &map);
        let next = p.explore.as_ref().unwrap();
        assert_eq!(next.plan.steps.len(), first.plan.steps.len() - 1);
        assert_eq!(next.from, next_state(&map, first.from, step));
        // Another action than the next step leaves the way as it is.
        let other = if step == Action::Forward {
            Action::Backward
        } else {
            Action::Forward
        };
        let before = p.explore.clone();
        p.follow(other, &map);
        assert_eq!(p.explore, before);
    }

    #[test]
    fn the_next_state_turns_on_the_spot_and_steps_along_the_heading() {
        let map = GeoSemMap::new(8, 0.25);
        assert_eq!(next_state(&map, (0, 0, 7), Action::RotateLeft), (0, 0, 0));
        assert_eq!(next_state(&map, (0, 0, 0), Action::RotateRight), (0, 0, 7));
        assert_eq!(next_state(&map, (2, 3, 1), Action::Forward), (3, 4, 1));
        assert_eq!(next_state(&map, (2, 3, 1), Action::Backward), (2, 3, 1));
    }

    #[test]
    fn backtrack_candidates_are_the_reachable_ones_of_the_best_score() {
        let p = planner();
        let mut map = GeoSemMap::new(8, 0.25);
        map.apply(Action::Forward, Outcome::Moved);
        map.apply(Action::Forward, Outcome::Moved);
        // (9, 9) was never travelled to: not reachable.
        let frontier = [((0, 0), 4, 0.5), ((9, 9), 0, 0.9), ((1, 0), 2, 0.5)];
        assert_eq!(
            p.best_backtrack_candidates(&map, &frontier),
            vec![(0, 0, 4, 0.5, 2), (1, 0, 2, 0.5, 1)]
        );
        let best = [((0, 0), 4, 0.5), ((1, 0), 2, 0.7)];
        assert_eq!(
            p.best_backtrack_candidates(&map, &best),
            vec![(1, 0, 2, 0.7, 1)]
        );
        assert!(p
            .best_backtrack_candidates(&map, &[((9, 9), 0, 0.9)])
            .is_empty());
    }
}
