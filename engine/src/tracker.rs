//! The target tracker: every sighting of the target fused into tracks
//! ([`crate::sightings`]), the belief in where the target is (kept when it
//! leaves the view), the views of that place that missed it (it is given
//! up after enough of them), and the target lost over the top of the view
//! by a step forward (`lost_above`, `hidden_nearer`).

use crate::camera::Camera;
use crate::facts::AreaDetection;
use crate::grid::{FloorGrid, State};
use crate::map::GeoSemMap;
use crate::policy::{Sym, F};
use crate::sightings::Sightings;
use crate::types::{Action, BBox, Outcome, Pose};
use std::collections::{BTreeMap, HashMap, HashSet};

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
    pub fn estimate(&self) -> Option<(f64, f64)> {
        self.belief.map(|b| b.at)
    }

    /// The views of the believed place that missed the target.
    pub fn view_misses(&self) -> &HashSet<State> {
        &self.view_misses
    }

    /// Give up the belief (no way to a view of it is left).
    pub fn forget(&mut self) {
        self.belief = None;
    }

    /// The last action `last` from `before` ended with `outcome`: a step
    /// forward from where the target touched the top of the view hides its
    /// track from nearer, and (unless the robot backed up there before)
    /// says it was lost over the top.
    pub fn lost_above(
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
    pub fn fuse(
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
    pub fn glimpsed(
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
    pub fn acted(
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
    pub fn view_range(&self, params: &BTreeMap<String, f64>) -> (f64, f64) {
        let param = |name: &str| params.get(name).copied().unwrap_or(0.0);
        let track = self.belief.and_then(|b| b.track);
        match track.and_then(|t| self.hidden.get(&t)) {
            Some(&lost) => (
                (lost - 0.05).min(param("found_blocked") * 0.9),
                param("found_blocked") * 0.95,
            ),
            None => (0.0, param("found_estimate") * 0.95),
        }
    }

    /// Facing the believed place from within `range` and the target is not
    /// in view: hidden from here (or not there). It is given up when every
    /// place within two standard deviations of its belief has been in sight
    /// from a view that missed it (a glimpse without a belief: a few
    /// views), and after twice as many views at most.
    pub fn count_missed_view(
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
    pub fn target_memory(&self, map: &GeoSemMap, steps: u64, memory_steps: u32) -> Option<String> {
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
    pub fn hidden_nearer(&self) -> Vec<(i64, f64)> {
        self.hidden.iter().map(|(&t, &d)| (t as i64, d)).collect()
    }
}

