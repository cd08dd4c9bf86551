//! The target tracker: every sighting of the target fused into tracks
//! ([`crate::sightings`]), the belief in where the target is (kept when it
//! leaves the view), the views of that place that missed it (it is given
//! up after enough of them), and the target lost over the top of the view
//! by a step forward (`lost_above`, `hidden_nearer`).

use crate::camera::Camera;
use crate::facts::AreaDetection;
use crate::grid::{FloorGrid, State};
use crate::map::GeoSemMap;
use crate::params::EngineParams;
use crate::policy::{Sym, F};
use crate::sightings::Sightings;
use crate::types::{Action, BBox, Outcome, Pose};
use std::collections::{HashMap, HashSet};

/// Views of a target's estimated place that may miss it before it is given up.
const MAX_VIEW_MISSES: usize = 4;
/// A place counts as in sight this far (radians) inside the edge of the view.
const REGION_VIEW_MARGIN: f64 = 0.05;

/// The rules' `target_glimpse(detection, area, confidence)` rows.
pub(crate) type Glimpses = [(i64, Sym, F)];

/// Where the target is believed to be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TargetBelief {
    /// Metres, start frame (x forward at the start, y left).
    pub at: (f64, f64),
    /// The track it is the belief of (none: a glimpse without a place of
    /// its own fixed yet).
    pub track: Option<u64>,
}

/// The target's box touched the top of the view at a decision that drove on.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TopGlimpse {
    at: State,
    /// Its estimated distance then (metres).
    distance: f64,
    track: Option<u64>,
}

/// The last step forward lost the target over the top of the view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LostAbove {
    /// The state the step was taken from.
    pub from: State,
    /// Where the target was estimated then (metres).
    pub distance: f64,
}

/// Where the target was last glimpsed.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Glimpse {
    at: (i32, i32),
    heading: u8,
    /// The decision number.
    decision: u64,
}

/// What is known of the target's place in one episode.
#[derive(Debug, Default)]
pub(crate) struct TargetTracker {
    /// Every sighting of the target, fused into fixes of its place.
    sightings: Sightings,
    belief: Option<TargetBelief>,
    /// Tracks a step nearer lost over the top of the view, and the
    /// distance each was estimated at then: they are not seen from nearer.
    hidden: HashMap<u64, f64>,
    /// Views of the target's place reached without seeing it.
    view_misses: HashSet<State>,
    /// For each place the target could be (`Belief::region`), the views
    /// that had it in sight and did not see the target.
    region_misses: [HashSet<State>; 5],
    top_glimpse: Option<TopGlimpse>,
    /// States the robot backed up to because the target left the top of the
    /// view one step forward from them (once each).
    backed_to: HashSet<State>,
    seen_at: Option<Glimpse>,
}

impl TargetTracker {
    /// Where the target is believed to be (metres, start frame).
    pub(crate) fn estimate(&self) -> Option<(f64, f64)> {
        self.belief.map(|b| b.at)
    }

    /// The views of the believed place that missed the target.
    pub(crate) fn view_misses(&self) -> &HashSet<State> {
        &self.view_misses
    }

    /// Give up the belief (no way to a view of it is left).
    pub(crate) fn forget(&mut self) {
        self.belief = None;
    }

    /// The last action `last` from `before` ended with `outcome`: a step
    /// forward from where the target touched the top of the view hides its
    /// track from nearer, and (unless the robot backed up there before)
    /// says it was lost over the top.
    pub(crate) fn lost_above(
        &mut self,
        before: State,
        last: Option<Action>,
        outcome: Outcome,
    ) -> Option<LostAbove> {
        match (self.top_glimpse.take(), last, outcome) {
            (Some(g), Some(Action::Forward), Outcome::Moved) if g.at == before => {
                if let Some(t) = g.track {
                    let h = self.hidden.entry(t).or_insert(g.distance);
                    *h = h.min(g.distance);
                }
                (!self.backed_to.contains(&g.at)).then_some(LostAbove {
                    from: g.at,
                    distance: g.distance,
                })
            }
            _ => None,
        }
    }

    /// Replace the box-size distance of each target detection by the
    /// distance to the fix of all its sightings ([`crate::sightings`]), and
    /// name its track. Boxes cut at a side of the image (the centre is not
    /// the object's) and boxes whose shape is not the class's (partly
    /// hidden) do not move the fix; they join the track they fit and read
    /// its distance (none without a track). The tracks seen in this frame.
    pub(crate) fn fuse(
        &mut self,
        detections: &mut [AreaDetection],
        boxes: &[BBox],
        image: (u32, u32),
        camera: &Camera,
        targets: &[&str],
        sizes: &HashMap<String, [f64; 2]>,
    ) -> Vec<u64> {
        let from = camera.position();
        let hfov = camera.hfov();
        let (iw, ih) = (image.0.max(1) as f32, image.1.max(1) as f32);
        let mut seen = Vec::new();
        for (d, b) in detections.iter_mut().zip(boxes) {
            let Some(x) = d.x else { continue };
            if !targets.contains(&d.class.as_str()) {
                continue;
            }
            let bearing = camera.bearing_in_view(x);
            // A box cut at a side of the view is not centred on the object
            // and reads one side of it alone; a box of another shape than
            // its class's (partly hidden, seen steeply from above) reads its
            // distance loosely.
            let side_cut = b.x0 <= 0.5 || b.x1 >= iw - 0.5;
            let cut_v = b.y0 <= 0.5 || b.y1 >= ih - 0.5;
            let loose = match sizes.get(&d.class) {
                Some(size) if !cut_v && b.height() > 0.0 && size[1] > 0.0 => {
                    let shape = (b.width() as f64 / b.height() as f64) / (size[0] / size[1]);
                    !(0.5..=2.0).contains(&shape)
                }
                _ => false,
            };
            let track = match d.distance.filter(|_| !side_cut) {
                Some(dist) => {
                    let width = hfov * b.width() as f64 / iw as f64;
                    let (track, fixed) =
                        self.sightings
                            .add(&camera.pose, bearing, width, dist, cut_v, loose);
                    d.distance = Some(fixed);
                    Some(track)
                }
                None => {
                    // Its own distance is not trusted (a flat book cut at the
                    // side of the view reads its height alone: 2 m as 0.9 m);
                    // the fix of the track it joins stands in, else none.
                    let track = self.sightings.track_of(&camera.pose, bearing, d.distance);
                    d.distance = track.and_then(|t| self.sightings.fix_distance(t, from));
                    track
                }
            };
            d.track = track.map(|t| t as i64);
            seen.extend(track);
        }
        seen
    }

    /// The rules glimpsed the target (`glimpses` of `detections`) from the
    /// camera at `here` in decision `decision`: remember where, and believe
    /// the best glimpse's place: its track's fix when it has one (kept when
    /// it leaves the view), else this view's estimate.
    pub(crate) fn glimpsed(
        &mut self,
        glimpses: &Glimpses,
        detections: &[AreaDetection],
        camera: &Camera,
        here: State,
        decision: u64,
    ) {
        if !glimpses.is_empty() {
            self.seen_at = Some(Glimpse {
                at: (here.0, here.1),
                heading: here.2,
                decision,
            });
        }
        let best = glimpses
            .iter()
            .filter_map(|(id, _, c)| {
                let d = detections.get(*id as usize)?;
                Some((c.0, d.x?, d.distance?, d.track))
            })
            .max_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((_, x, d, track)) = best {
            let belief = track.and_then(|t| self.sightings.belief(t as u64));
            let at = match belief {
                Some(b) => (b.mean.x, b.mean.y),
                None => camera.point_at(x, d),
            };
            self.belief = Some(TargetBelief {
                at,
                track: track.map(|t| t as u64),
            });
            self.view_misses.clear();
            self.region_misses.iter_mut().for_each(|m| m.clear());
        }
    }

    /// The decision at `here` chose `action`. A step back from where the
    /// target was lost over the top is taken once per place; a step forward
    /// with the target touching the top of the view may lose it there.
    pub(crate) fn acted(
        &mut self,
        action: Action,
        lost_above: Option<LostAbove>,
        glimpses: &Glimpses,
        detections: &[AreaDetection],
        here: State,
    ) {
        if let (Some(lost), Action::Backward) = (lost_above, action) {
            self.backed_to.insert(lost.from);
        }
        if action == Action::Forward {
            self.top_glimpse = glimpses
                .iter()
                .filter(|(id, _, _)| detections.get(*id as usize).is_some_and(|d| d.at_top))
                .filter_map(|(id, _, _)| {
                    let d = detections.get(*id as usize)?;
                    Some((d.distance?, d.track.map(|t| t as u64)))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(distance, track)| TopGlimpse {
                    at: here,
                    distance,
                    track,
                });
        }
    }

    /// The distances (metres) to view the believed place from: no nearer
    /// than where a step nearer lost it over the top (and then as far as a
    /// stop there allows).
    pub(crate) fn view_range(&self, params: &EngineParams) -> (f64, f64) {
        let track = self.belief.and_then(|b| b.track);
        match track.and_then(|t| self.hidden.get(&t)) {
            Some(&lost) => (
                (lost - 0.05).min(params.found_blocked * 0.9),
                params.found_blocked * 0.95,
            ),
            None => (0.0, params.found_estimate * 0.95),
        }
    }

    /// Facing the believed place from within `range` and the target is not
    /// in view: hidden from here (or not there). It is given up when every
    /// place within two standard deviations of its belief has been in sight
    /// from a view that missed it (a glimpse without a belief: a few
    /// views), and after twice as many views at most.
    pub(crate) fn count_missed_view(
        &mut self,
        grid: &FloorGrid,
        pose: Pose,
        range: (f64, f64),
        camera: &Camera,
    ) {
        let here: State = (pose.x, pose.y, pose.heading);
        let Some(belief) = self.belief else { return };
        if !grid.faces_within(pose, belief.at, range) || !self.view_misses.insert(here) {
            return;
        }
        let fix = belief.track.and_then(|t| self.sightings.belief(t));
        if let Some(b) = &fix {
            let half = camera.hfov() * 0.5 - REGION_VIEW_MARGIN;
            for (p, misses) in b.region(2.0).iter().zip(&mut self.region_misses) {
                let v = camera.pose.inverse_transform_point(p);
                let r = v.coords.norm();
                if v.y.atan2(v.x).abs() <= half && r >= range.0 - 0.25 && r <= range.1 + 0.5 {
                    misses.insert(here);
                }
            }
        }
        let n = self.view_misses.len();
        let seen_empty = match fix {
            Some(_) => self.region_misses.iter().all(|m| !m.is_empty()),
            None => true,
        };
        if (n >= MAX_VIEW_MISSES && seen_empty) || n >= 2 * MAX_VIEW_MISSES {
            self.belief = None;
        }
    }

    /// The `target_memory` fact: the turn back toward where the target was
    /// glimpsed from here, at most `memory_steps` decisions ago.
    pub(crate) fn target_memory(
        &self,
        map: &GeoSemMap,
        steps: u64,
        memory_steps: u32,
    ) -> Option<String> {
        let pose = map.pose();
        match self.seen_at {
            Some(g)
                if g.at == (pose.x, pose.y)
                    && g.heading != pose.heading
                    && steps - g.decision <= memory_steps as u64 =>
            {
                Some(map.turn_toward(g.heading).name().to_string())
            }
            _ => None,
        }
    }

    /// The `hidden_nearer` facts: tracks lost over the top and where.
    pub(crate) fn hidden_nearer(&self) -> Vec<(i64, f64)> {
        self.hidden.iter().map(|(&t, &d)| (t as i64, d)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy::intern;

    const HFOV: f64 = 70.0;
    const IMAGE: (u32, u32) = (300, 200);

    fn sizes() -> HashMap<String, [f64; 2]> {
        [("Cup".to_string(), [0.1, 0.1])].into_iter().collect()
    }

    /// A Cup straight ahead, `distance` metres away by its box size.
    fn cup_ahead(distance: Option<f64>) -> AreaDetection {
        AreaDetection {
            class: "Cup".into(),
            confidence: 0.9,
            area: "middle".into(),
            x: Some(0.5),
            novelty: None,
            distance,
            track: None,
            at_top: false,
        }
    }

    /// A square box in the middle of the image, cut by no edge.
    fn middle_box() -> BBox {
        BBox::new(140.0, 90.0, 160.0, 110.0)
    }

    fn glimpse_of_first() -> Vec<(i64, Sym, F)> {
        vec![(0, intern("middle"), F(0.9))]
    }

    fn state(map: &GeoSemMap) -> State {
        let p = map.pose();
        (p.x, p.y, p.heading)
    }

    #[test]
    fn two_sightings_from_two_poses_fuse_into_one_track_and_a_belief() {
        let mut tracker = TargetTracker::default();
        let mut map = GeoSemMap::new(8, 0.25);
        let mut tracks = Vec::new();
        for distance in [2.0, 1.75] {
            let camera = Camera::at(&map, HFOV);
            let mut dets = vec![cup_ahead(Some(distance))];
            let seen = tracker.fuse(
                &mut dets,
                &[middle_box()],
                IMAGE,
                &camera,
                &["Cup"],
                &sizes(),
            );
            assert_eq!(seen.len(), 1);
            assert_eq!(dets[0].track, Some(seen[0] as i64));
            assert!((dets[0].distance.unwrap() - distance).abs() < 0.05);
            tracks.extend(seen);
            tracker.glimpsed(&glimpse_of_first(), &dets, &camera, state(&map), 1);
            map.apply(Action::Forward, Outcome::Moved);
        }
        assert_eq!(tracks[0], tracks[1], "one object, one track");
        let at = tracker.estimate().expect("a belief");
        assert!((at.0 - 2.0).abs() < 0.05 && at.1.abs() < 0.05, "{at:?}");
        assert_eq!(tracker.belief.and_then(|b| b.track), Some(tracks[0]));
    }

    #[test]
    fn detections_of_other_classes_are_not_tracked() {
        let mut tracker = TargetTracker::default();
        let camera = Camera::at(&GeoSemMap::new(8, 0.25), HFOV);
        let mut dets = vec![AreaDetection {
            class: "Table".into(),
            ..cup_ahead(Some(2.0))
        }];
        let seen = tracker.fuse(
            &mut dets,
            &[middle_box()],
            IMAGE,
            &camera,
            &["Cup"],
            &sizes(),
        );
        assert!(seen.is_empty());
        assert_eq!(dets[0].track, None);
        assert_eq!(dets[0].distance, Some(2.0), "its own distance is kept");
    }

    #[test]
    fn a_box_cut_at_a_side_joins_no_track_and_loses_its_distance() {
        let mut tracker = TargetTracker::default();
        let camera = Camera::at(&GeoSemMap::new(8, 0.25), HFOV);
        let mut dets = vec![cup_ahead(Some(2.0))];
        let cut = BBox::new(0.0, 90.0, 20.0, 110.0);
        let seen = tracker.fuse(&mut dets, &[cut], IMAGE, &camera, &["Cup"], &sizes());
        assert!(seen.is_empty());
        assert_eq!(dets[0].distance, None);
    }

    #[test]
    fn a_glimpse_without_a_distance_gives_no_belief_but_is_remembered() {
        let mut tracker = TargetTracker::default();
        let mut map = GeoSemMap::new(8, 0.25);
        let camera = Camera::at(&map, HFOV);
        let dets = vec![cup_ahead(None)];
        tracker.glimpsed(&glimpse_of_first(), &dets, &camera, state(&map), 3);
        assert_eq!(tracker.estimate(), None);
        // Turned away from where it was glimpsed: the memory turns back.
        map.apply(Action::RotateLeft, Outcome::Moved);
        assert_eq!(
            tracker.target_memory(&map, 5, 8).as_deref(),
            Some("rotate_right")
        );
        assert_eq!(tracker.target_memory(&map, 12, 8), None, "too long ago");
    }

    #[test]
    fn a_glimpse_without_a_track_is_believed_where_this_view_puts_it() {
        let mut tracker = TargetTracker::default();
        let map = GeoSemMap::new(8, 0.25);
        let camera = Camera::at(&map, HFOV);
        tracker.glimpsed(
            &glimpse_of_first(),
            &[cup_ahead(Some(1.5))],
            &camera,
            state(&map),
            1,
        );
        let at = tracker.estimate().unwrap();
        assert!((at.0 - 1.5).abs() < 1e-9 && at.1.abs() < 1e-9, "{at:?}");
        assert!(
            tracker.target_memory(&map, 1, 8).is_none(),
            "facing it already"
        );
    }

    #[test]
    fn a_step_forward_that_loses_the_target_over_the_top_hides_its_track() {
        let mut tracker = TargetTracker::default();
        let here = (0, 0, 0);
        let dets = vec![AreaDetection {
            track: Some(7),
            at_top: true,
            ..cup_ahead(Some(0.9))
        }];
        tracker.acted(Action::Forward, None, &glimpse_of_first(), &dets, here);
        let lost = tracker.lost_above(here, Some(Action::Forward), Outcome::Moved);
        assert_eq!(
            lost,
            Some(LostAbove {
                from: here,
                distance: 0.9
            })
        );
        assert_eq!(tracker.hidden_nearer(), vec![(7, 0.9)]);
        // Backed up there once: the same loss does not ask for it again.
        tracker.acted(Action::Backward, lost, &glimpse_of_first(), &dets, here);
        tracker.acted(Action::Forward, None, &glimpse_of_first(), &dets, here);
        assert_eq!(
            tracker.lost_above(here, Some(Action::Forward), Outcome::Moved),
            None
        );
    }

    #[test]
    fn a_blocked_step_or_a_box_below_the_top_loses_nothing() {
        let mut tracker = TargetTracker::default();
        let here = (0, 0, 0);
        let top = vec![AreaDetection {
            at_top: true,
            ..cup_ahead(Some(0.9))
        }];
        tracker.acted(Action::Forward, None, &glimpse_of_first(), &top, here);
        assert_eq!(
            tracker.lost_above(here, Some(Action::Forward), Outcome::Blocked),
            None
        );
        let below = vec![cup_ahead(Some(0.9))];
        tracker.acted(Action::Forward, None, &glimpse_of_first(), &below, here);
        assert_eq!(
            tracker.lost_above(here, Some(Action::Forward), Outcome::Moved),
            None
        );
        assert!(tracker.hidden_nearer().is_empty());
    }

    #[test]
    fn a_target_hidden_nearer_is_viewed_from_no_nearer_than_it_was_lost() {
        let params = EngineParams {
            clearance: 0.5,
            frontier_worth_s: 0.0,
            found_estimate: 1.2,
            found_blocked: 1.4,
        };
        let mut tracker = TargetTracker::default();
        let (lo, hi) = tracker.view_range(&params);
        assert_eq!(lo, 0.0);
        assert!((hi - 1.14).abs() < 1e-9);
        tracker.belief = Some(TargetBelief {
            at: (1.0, 0.0),
            track: Some(3),
        });
        tracker.hidden.insert(3, 0.8);
        let (lo, hi) = tracker.view_range(&params);
        assert!(
            (lo - 0.75).abs() < 1e-9 && (hi - 1.33).abs() < 1e-9,
            "{lo} {hi}"
        );
    }

    #[test]
    fn a_belief_without_a_fix_is_given_up_after_four_views_that_miss_it() {
        let mut tracker = TargetTracker::default();
        let grid = FloorGrid::new(8, 0.25, 0.2);
        tracker.belief = Some(TargetBelief {
            at: (1.0, 0.0),
            track: None,
        });
        let range = (0.0, 1.14);
        let mut map = GeoSemMap::new(8, 0.25);
        for k in 0..4 {
            assert!(tracker.estimate().is_some(), "given up after {k} views");
            let camera = Camera::at(&map, HFOV);
            // The same view twice counts once.
            tracker.count_missed_view(&grid, map.pose(), range, &camera);
            tracker.count_missed_view(&grid, map.pose(), range, &camera);
            assert_eq!(tracker.view_misses().len(), k + 1);
            map.apply(Action::Forward, Outcome::Moved);
        }
        assert_eq!(tracker.estimate(), None);
    }

    #[test]
    fn a_view_facing_away_from_the_belief_is_no_miss() {
        let mut tracker = TargetTracker::default();
        let grid = FloorGrid::new(8, 0.25, 0.2);
        tracker.belief = Some(TargetBelief {
            at: (-1.0, 0.0),
            track: None,
        });
        let map = GeoSemMap::new(8, 0.25);
        let camera = Camera::at(&map, HFOV);
        tracker.count_missed_view(&grid, map.pose(), (0.0, 1.14), &camera);
        assert!(tracker.view_misses().is_empty());
    }
}
