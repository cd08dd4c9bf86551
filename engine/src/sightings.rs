//! Where a target is, from every sighting of it: each view gives a bearing
//! (the box centre) and a distance from the box size and the class's
//! apparent size. The size is off by up to a quarter for one object seen at
//! an angle, and the error is the same from view to view; the bearings seen
//! from the places the robot drove through are not. A least-squares fix of
//! all the sightings of one object (bearings tight, distances loose) lets
//! the parallax of the robot's own motion correct the size estimate: the
//! distance from here to the fix is what the stop rule reads.
//!
//! The fix is also the target's belief once it leaves the view: its mean and
//! covariance (the inverse of the fit's information matrix, with a floor for
//! the size error every view shares) say where it can be and how sure that
//! is (`Sightings::belief`). Poses are `Isometry2` (metres and radians, start
//! frame), the geometry nalgebra's.

use nalgebra::{Isometry2, Matrix2, Point2, Vector2};

/// One sighting: where the robot was (metres, start frame), the bearing of
/// the box centre (radians, start frame), the distance estimated from the box
/// size (none: the bearing alone counts), and how far the bearing is
/// trusted (radians).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sighting {
    from: Point2<f64>,
    bearing: f64,
    distance: Option<f64>,
    bearing_sd: f64,
    /// How far the distance is trusted, in parts of itself.
    distance_sd: f64,
}

/// The sightings of one object and the fix of its place.
#[derive(Debug, Clone, PartialEq)]
struct Track {
    /// Stable for the episode: the stream's windowed facts name tracks by it.
    id: u64,
    sightings: Vec<Sighting>,
    at: Point2<f64>,
    /// The fit's information matrix at `at` (none: not solved yet).
    information: Matrix2<f64>,
}

/// Where a target is believed to be: the mean and covariance (metres, start
/// frame) of the fix of its track, and how far it was seen from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Belief {
    /// The track it is the fix of.
    pub track: u64,
    pub mean: Point2<f64>,
    pub covariance: Matrix2<f64>,
    /// The nearest and farthest it was seen from (metres).
    pub seen_within: (f64, f64),
    /// How many sightings the fix rests on.
    pub sightings: usize,
}

impl Belief {
    /// The Mahalanobis distance of `p` from the mean (the tests' measure of
    /// how well a fix fits).
    #[cfg(test)]
    pub(crate) fn mahalanobis(&self, p: Point2<f64>) -> f64 {
        let d = p - self.mean;
        match self.covariance.try_inverse() {
            Some(inv) => (d.transpose() * inv * d)[(0, 0)].max(0.0).sqrt(),
            None => f64::INFINITY,
        }
    }

    /// The places it could be: the mean and the ends of the `k`-sigma
    /// ellipse's axes.
    pub(crate) fn region(&self, k: f64) -> [Point2<f64>; 5] {
        let e = self.covariance.symmetric_eigen();
        let axis = |i: usize| {
            e.eigenvectors.column(i).into_owned() * (e.eigenvalues[i].max(0.0).sqrt() * k)
        };
        let (a, b) = (axis(0), axis(1));
        [
            self.mean,
            self.mean + a,
            self.mean - a,
            self.mean + b,
            self.mean - b,
        ]
    }

    /// The semi-axes (metres) of the `k`-sigma ellipse, largest first.
    #[cfg(test)]
    pub(crate) fn radii(&self, k: f64) -> (f64, f64) {
        let e = self.covariance.symmetric_eigen().eigenvalues;
        let (a, b) = (e[0].max(0.0).sqrt() * k, e[1].max(0.0).sqrt() * k);
        (a.max(b), a.min(b))
    }
}

/// The bearing of a box centre is trusted to this (radians), at best.
const BEARING_SD: f64 = 0.25 * std::f64::consts::PI / 180.0;
/// ... and to this part of the box's angular width (a box seen at an angle
/// is not centred on the object).
const BEARING_SD_PER_WIDTH: f64 = 0.05;
/// A size-based distance is trusted to this part of itself, and a box whose
/// shape is not its class's (partly hidden, seen at a steep angle) to this.
const DISTANCE_SD: f64 = 0.3;
const LOOSE_DISTANCE_SD: f64 = 1.0;
/// A sighting belongs to a track whose fix lies within this bearing
/// (radians) and this part of its distance.
const GATE_BEARING: f64 = 4.0 * std::f64::consts::PI / 180.0;
const GATE_DISTANCE: f64 = 0.4;
/// Sightings kept per track, tracks kept.
const MAX_SIGHTINGS: usize = 30;
const MAX_TRACKS: usize = 6;
/// The part of the fix's uncertainty no number of views removes (metres):
/// a size that is off makes every view's distance off the same way.
const FLOOR_SD: f64 = 0.1;

/// The angle `a` in (-pi, pi].
fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let r = a.rem_euclid(t);
    if r > std::f64::consts::PI {
        r - t
    } else {
        r
    }
}

impl Track {
    /// One Gauss-Newton system at `at`: the information matrix and the
    /// right-hand side (bearings in their standard deviations, distances in
    /// theirs).
    fn normal_equations(&self, at: Point2<f64>) -> (Matrix2<f64>, Vector2<f64>) {
        let mut a = Matrix2::zeros();
        let mut b = Vector2::zeros();
        for s in &self.sightings {
            let d = at - s.from;
            let r2 = d.norm_squared();
            if r2 < 1e-6 {
                continue;
            }
            let r = r2.sqrt();
            let bearing_row = (
                Vector2::new(-d.y / r2, d.x / r2) / s.bearing_sd,
                wrap(d.y.atan2(d.x) - s.bearing) / s.bearing_sd,
            );
            let distance_row = s.distance.map(|dist| {
                let sd = s.distance_sd * dist;
                (d / r / sd, (r - dist) / sd)
            });
            for (j, res) in std::iter::once(bearing_row).chain(distance_row) {
                a += j * j.transpose();
                b -= j * res;
            }
        }
        (a, b)
    }

    /// Gauss-Newton from the current fix.
    fn solve(&mut self) {
        let mut x = self.at;
        for _ in 0..15 {
            let (a, b) = self.normal_equations(x);
            if a.determinant().abs() < 1e-12 {
                break;
            }
            let Some(u) = a.try_inverse().map(|inv| inv * b) else {
                break;
            };
            if !(u.x.is_finite() && u.y.is_finite()) {
                break;
            }
            x += u;
            if u.norm() < 1e-4 {
                break;
            }
        }
        self.at = x;
        self.information = self.normal_equations(x).0;
    }

    /// The fit's covariance, with the floor no view removes (none: the
    /// sightings do not fix a place, bearings from one spot alone).
    fn covariance(&self) -> Option<Matrix2<f64>> {
        let cov = self.information.try_inverse()?;
        (cov.iter().all(|v| v.is_finite()) && cov[(0, 0)] >= 0.0 && cov[(1, 1)] >= 0.0)
            .then(|| cov + Matrix2::identity() * FLOOR_SD * FLOOR_SD)
    }

    /// How well a sighting fits this track's fix: the bearing's and the
    /// distance's misfit in parts of their gates (`None`: off the bearing gate).
    fn misfit(&self, from: Point2<f64>, bearing: f64, distance: f64) -> Option<(f64, f64)> {
        let d = self.at - from;
        let r = d.norm();
        if r < 0.05 {
            return None;
        }
        let eb = wrap(d.y.atan2(d.x) - bearing).abs() / GATE_BEARING;
        let er = (distance / r - 1.0).abs() / GATE_DISTANCE;
        (eb < 1.0).then_some((eb, er))
    }

    fn has_distance(&self) -> bool {
        self.sightings.iter().any(|s| s.distance.is_some())
    }

    fn has_trusted_distance(&self) -> bool {
        self.sightings
            .iter()
            .any(|s| s.distance.is_some() && s.distance_sd <= DISTANCE_SD)
    }
}

/// Where the camera is and the bearing of a box centre from it: the start
/// frame's point and the box's bearing in it.
fn ray(view: &Isometry2<f64>, bearing_in_view: f64) -> (Point2<f64>, f64) {
    (
        Point2::from(view.translation.vector),
        wrap(view.rotation.angle() + bearing_in_view),
    )
}

/// The tracks of the target's sightings in one episode.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Sightings {
    tracks: Vec<Track>,
    next_id: u64,
}

impl Sightings {
    /// The track a sighting from `view` at `bearing` (radians, left of the
    /// view's axis) would join, without adding it (a box whose place is not
    /// trusted enough to move the fix: cut at a side, partly hidden): the
    /// best fit within the gates, else, with no distance or none fitting,
    /// the best on the bearing alone.
    pub(crate) fn track_of(
        &self,
        view: &Isometry2<f64>,
        bearing: f64,
        distance: Option<f64>,
    ) -> Option<u64> {
        let (from, bearing) = ray(view, bearing);
        let fit = |with_distance: bool| {
            self.tracks
                .iter()
                .filter_map(|t| {
                    let d = distance.unwrap_or(0.0);
                    let m = t.misfit(from, bearing, d)?;
                    match with_distance {
                        true => (m.1 < 1.0).then_some((m.0 + m.1, t.id)),
                        false => Some((m.0, t.id)),
                    }
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, id)| id)
        };
        match distance {
            Some(_) => fit(true).or_else(|| fit(false)),
            None => fit(false),
        }
    }

    /// The distance from `from` to the fix of track `id`, when the fix rests
    /// on a distance (a track of bearings alone has no place yet).
    pub(crate) fn fix_distance(&self, id: u64, from: Point2<f64>) -> Option<f64> {
        let t = self.tracks.iter().find(|t| t.id == id)?;
        t.has_distance().then(|| (t.at - from).norm())
    }

    /// The belief in track `id`'s place (none: no such track, or its
    /// sightings fix no place).
    pub(crate) fn belief(&self, id: u64) -> Option<Belief> {
        let t = self.tracks.iter().find(|t| t.id == id)?;
        if !t.has_distance() {
            return None;
        }
        let covariance = t.covariance()?;
        let (near, far) = t
            .sightings
            .iter()
            .map(|s| (t.at - s.from).norm())
            .fold((f64::INFINITY, 0.0f64), |(n, f), r| (n.min(r), f.max(r)));
        Some(Belief {
            track: t.id,
            mean: t.at,
            covariance,
            seen_within: (near, far),
            sightings: t.sightings.len(),
        })
    }

    /// Add a sighting from `view` at `bearing` (radians, left of the view's
    /// axis) of a box `width` radians wide, estimated `distance` metres away;
    /// the track it joined (or started) and the distance from the view to
    /// the fix of the object's place. A box `cut` at the top or bottom of the
    /// image may show a sliver of the object only: when its distance does
    /// not fit a track its bearing does, the bearing alone joins that track.
    /// A `loose` distance (a box not of its class's shape) weighs little.
    pub(crate) fn add(
        &mut self,
        view: &Isometry2<f64>,
        bearing: f64,
        width: f64,
        distance: f64,
        cut: bool,
        loose: bool,
    ) -> (u64, f64) {
        let (from, bearing) = ray(view, bearing);
        let mut s = Sighting {
            from,
            bearing,
            distance: Some(distance),
            bearing_sd: BEARING_SD.max(BEARING_SD_PER_WIDTH * width),
            distance_sd: if loose {
                LOOSE_DISTANCE_SD
            } else {
                DISTANCE_SD
            },
        };
        let i = match self.choose_track(&mut s, distance, cut, loose) {
            Some(i) => i,
            None => self.new_track(from, bearing, distance),
        };
        let t = &mut self.tracks[i];
        t.sightings.push(s);
        if t.sightings.len() > MAX_SIGHTINGS {
            t.sightings.remove(0);
        }
        t.solve();
        (t.id, (t.at - from).norm())
    }

    /// The track sighting `s` (its `distance` estimated, the box `cut` at
    /// the top or bottom, the distance `loose`) joins, and whether its
    /// distance counts (`s.distance`); none: it starts a track.
    fn choose_track(
        &self,
        s: &mut Sighting,
        distance: f64,
        cut: bool,
        loose: bool,
    ) -> Option<usize> {
        let (from, bearing) = (s.from, s.bearing);
        let fits = |t: &Track| t.misfit(from, bearing, distance);
        let best = self
            .tracks
            .iter()
            .enumerate()
            .filter_map(|(i, t)| fits(t).filter(|m| m.1 < 1.0).map(|m| (m.0 + m.1, i)))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, i)| i);
        let bearing_only = || {
            self.tracks
                .iter()
                .enumerate()
                .filter_map(|(i, t)| fits(t).map(|m| (m.0, i)))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, i)| i)
        };
        let best = match best {
            None if cut => bearing_only().inspect(|_| s.distance = None),
            b => b,
        };
        // A loose distance only stands in while the track has no trusted one:
        // beside trusted views it would pull the fix off (a partly hidden box).
        match best.or_else(|| loose.then(bearing_only).flatten()) {
            Some(i) if loose && self.tracks[i].has_trusted_distance() => {
                s.distance = None;
                Some(i)
            }
            b => b.filter(|&i| !loose || fits(&self.tracks[i]).is_some_and(|m| m.1 < 1.0)),
        }
    }

    /// Start a track at `distance` along `bearing` from `from`; its index.
    fn new_track(&mut self, from: Point2<f64>, bearing: f64, distance: f64) -> usize {
        if self.tracks.len() >= MAX_TRACKS {
            // The track seen least (of those, the oldest) makes room:
            // a false detection's track has one sighting, the
            // target's many, however early it was started.
            let fewest = self
                .tracks
                .iter()
                .enumerate()
                .min_by_key(|(i, t)| (t.sightings.len(), *i))
                .map(|(i, _)| i);
            if let Some(i) = fewest {
                self.tracks.remove(i);
            }
        }
        self.next_id += 1;
        self.tracks.push(Track {
            id: self.next_id,
            sightings: Vec::new(),
            at: from + Vector2::new(bearing.cos(), bearing.sin()) * distance,
            information: Matrix2::zeros(),
        });
        self.tracks.len() - 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A view from `(x, y)` along the start frame's x axis.
    fn iso(at: (f64, f64)) -> Isometry2<f64> {
        Isometry2::new(Vector2::new(at.0, at.1), 0.0)
    }

    /// Sightings of a point at (2, 1) from a path along x, with distances
    /// 20 % short (a size table that is off): the fix corrects them.
    #[test]
    fn parallax_corrects_a_size_that_is_off() {
        let target = (2.0f64, 1.0f64);
        let mut s = Sightings::default();
        let mut last = 0.0;
        for k in 0..5 {
            let from = (k as f64 * 0.25, 0.0);
            let (dx, dy) = (target.0 - from.0, target.1 - from.1);
            let true_d = dx.hypot(dy);
            last = s
                .add(&iso(from), dy.atan2(dx), 0.05, 0.8 * true_d, false, false)
                .1;
            if k == 4 {
                assert!((last - true_d).abs() < 0.05 * true_d, "{last} vs {true_d}");
            }
        }
        assert!(last > 0.0);
    }

    /// One sighting alone: its own estimate.
    #[test]
    fn one_sighting_is_its_estimate() {
        let mut s = Sightings::default();
        let (_, d) = s.add(&iso((0.0, 0.0)), 0.3, 0.05, 1.7, false, false);
        assert!((d - 1.7).abs() < 1e-6, "{d}");
    }

    /// A sliver of the object at the top of the view (a box far too small)
    /// on the bearing of a track: the bearing joins it, the distance is the
    /// fix's.
    #[test]
    fn a_cut_sliver_keeps_the_fix() {
        let target = (1.5f64, 0.5f64);
        let mut s = Sightings::default();
        for k in 0..3 {
            let from = (k as f64 * 0.25, 0.0);
            let (dx, dy) = (target.0 - from.0, target.1 - from.1);
            s.add(&iso(from), dy.atan2(dx), 0.05, dx.hypot(dy), false, false);
        }
        let from = (0.75, 0.0);
        let (dx, dy) = (target.0 - from.0, target.1 - from.1);
        let (_, d) = s.add(&iso(from), dy.atan2(dx), 0.01, 8.0, true, false);
        assert!((d - dx.hypot(dy)).abs() < 0.05, "{d}");
        assert_eq!(s.tracks.len(), 1);
    }

    /// A sighting far off the fix starts a track of its own.
    #[test]
    fn another_object_gets_another_track() {
        let mut s = Sightings::default();
        let (a, _) = s.add(&iso((0.0, 0.0)), 0.0, 0.05, 2.0, false, false);
        let (b, d) = s.add(&iso((0.0, 0.0)), 1.0, 0.05, 3.0, false, false);
        assert!((d - 3.0).abs() < 1e-6, "{d}");
        assert_eq!(s.tracks.len(), 2);
        assert_ne!(a, b);
        // Seen again from elsewhere: the first object's track, by its id.
        let (a2, _) = s.add(
            &iso((0.5, 0.0)),
            (-0.0f64).atan2(1.5),
            0.05,
            1.5,
            false,
            false,
        );
        assert_eq!(a2, a);
        assert_eq!(s.track_of(&iso((0.0, 0.0)), 1.0, None), Some(b));
    }

    /// False detections scattered around do not push the target's track
    /// out: the track seen least makes room.
    #[test]
    fn one_off_tracks_make_room_before_the_target_track() {
        let mut s = Sightings::default();
        let (target, _) = s.add(&iso((0.0, 0.0)), 0.0, 0.05, 2.0, false, false);
        s.add(&iso((0.25, 0.0)), 0.0, 0.05, 1.75, false, false);
        for k in 0..10 {
            s.add(
                &iso((0.0, 0.0)),
                0.5 + 0.3 * k as f64,
                0.05,
                3.0,
                false,
                false,
            );
        }
        assert!(s.tracks.len() <= MAX_TRACKS);
        assert!(s.tracks.iter().any(|t| t.id == target));
    }

    /// One view: the belief is long along the line of sight (the size-based
    /// distance is loose) and narrow across it (the bearing is tight).
    #[test]
    fn one_view_is_uncertain_along_its_line_of_sight() {
        let mut s = Sightings::default();
        let (id, _) = s.add(&iso((0.0, 0.0)), 0.0, 0.05, 2.0, false, false);
        let b = s.belief(id).expect("a belief");
        assert!((b.mean.x - 2.0).abs() < 1e-6 && b.mean.y.abs() < 1e-6);
        let (sx, sy) = (b.covariance[(0, 0)].sqrt(), b.covariance[(1, 1)].sqrt());
        assert!(
            (sx - (0.6f64.powi(2) + FLOOR_SD.powi(2)).sqrt()).abs() < 0.02,
            "{sx}"
        );
        assert!(sy < 0.15, "{sy}");
        assert_eq!(b.seen_within, (2.0, 2.0));
        // A point on the line of sight 0.5 m beyond is nearer, in its
        // standard deviations, than one 0.5 m to the side.
        assert!(b.mahalanobis(Point2::new(2.5, 0.0)) < b.mahalanobis(Point2::new(2.0, 0.5)));
    }

    /// Views from two sides: the bearings cross, and the belief is small
    /// both ways.
    #[test]
    fn views_from_two_sides_shrink_the_belief() {
        let target = Point2::new(2.0, 0.0);
        let mut s = Sightings::default();
        let mut id = 0;
        for from in [Point2::new(0.0, 0.0), Point2::new(2.0, -2.0)] {
            let d = target - from;
            id = s
                .add(
                    &iso((from.x, from.y)),
                    d.y.atan2(d.x),
                    0.05,
                    d.norm(),
                    false,
                    false,
                )
                .0;
        }
        let b = s.belief(id).expect("a belief");
        let (major, minor) = b.radii(1.0);
        assert!(major < 0.2 && minor <= major, "{major} {minor}");
        assert!((b.mean - target).norm() < 0.1, "{:?}", b.mean);
        assert_eq!(b.sightings, 2);
    }

    /// Bearings alone from one spot fix no place: no belief.
    #[test]
    fn a_track_of_bearings_alone_has_no_belief() {
        let mut s = Sightings::default();
        let (id, _) = s.add(&iso((0.0, 0.0)), 0.0, 0.05, 2.0, false, false);
        // A cut sliver far off the distance joins on its bearing alone.
        s.add(&iso((0.0, 0.0)), 0.0, 0.01, 9.0, true, false);
        assert!(s.belief(id).is_some());
        assert!(s.belief(id + 1).is_none());
    }

    /// A loose distance (a box of another shape than its class's) moves the
    /// fix less than a trusted one.
    #[test]
    fn a_loose_distance_weighs_less() {
        let fix = |loose: bool| {
            let mut s = Sightings::default();
            s.add(&iso((0.0, 0.0)), 0.0, 0.05, 2.0, false, false);
            s.add(&iso((0.25, 0.0)), 0.0, 0.05, 2.3, false, loose).1
        };
        // The view from 0.25 m nearer reads 2.3 m: trusted, it pulls the fix
        // out further than loose.
        assert!(fix(false) > fix(true), "{} {}", fix(false), fix(true));
    }

    /// The region of one view is long along its line of sight; its points
    /// lie on the mean's line and across it.
    #[test]
    fn the_region_spans_the_two_sigma_ellipse() {
        let mut s = Sightings::default();
        let (id, _) = s.add(&iso((0.0, 0.0)), 0.0, 0.05, 2.0, false, false);
        let b = s.belief(id).expect("a belief");
        let r = b.region(2.0);
        assert_eq!(r[0], b.mean);
        for p in &r[1..] {
            assert!((b.mahalanobis(*p) - 2.0).abs() < 1e-6, "{p:?}");
        }
        let along = r[1..].iter().map(|p| (p.x - 2.0).abs()).fold(0.0, f64::max);
        assert!(along > 1.0, "{along}");
    }
}
