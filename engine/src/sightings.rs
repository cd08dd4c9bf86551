//! Where a target is, from every sighting of it: each view gives a bearing
//! (the box centre) and a distance from the box size and the class's
//! apparent size. The size is off by up to a quarter for one object seen at
//! an angle, and the error is the same from view to view; the bearings seen
//! from the places the robot drove through are not. A least-squares fix of
//! all the sightings of one object (bearings tight, distances loose) lets
//! the parallax of the robot's own motion correct the size estimate: the
//! distance from here to the fix is what the stop rule reads.

/// One sighting: where the robot was (metres, start frame), the bearing of
/// the box centre (radians, start frame), the distance estimated from the box
/// size (none: the bearing alone counts), and how far the bearing is
/// trusted (radians).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sighting {
    from: (f64, f64),
    bearing: f64,
    distance: Option<f64>,
    bearing_sd: f64,
}

/// The sightings of one object and the fix of its place.
#[derive(Debug, Clone, PartialEq)]
struct Track {
    /// Stable for the episode: the stream's windowed facts name tracks by it.
    id: u64,
    sightings: Vec<Sighting>,
    at: (f64, f64),
}

/// The bearing of a box centre is trusted to this (radians), at best.
const BEARING_SD: f64 = 0.25 * std::f64::consts::PI / 180.0;
/// ... and to this part of the box's angular width (a box seen at an angle
/// is not centred on the object).
const BEARING_SD_PER_WIDTH: f64 = 0.05;
/// A size-based distance is trusted to this part of itself.
const DISTANCE_SD: f64 = 0.3;
/// A sighting belongs to a track whose fix lies within this bearing
/// (radians) and this part of its distance.
const GATE_BEARING: f64 = 4.0 * std::f64::consts::PI / 180.0;
const GATE_DISTANCE: f64 = 0.4;
/// Sightings kept per track, tracks kept.
const MAX_SIGHTINGS: usize = 30;
const MAX_TRACKS: usize = 6;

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
    /// Gauss-Newton from the current fix.
    fn solve(&mut self) {
        let (mut x, mut y) = self.at;
        for _ in 0..15 {
            let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for s in &self.sightings {
                let (dx, dy) = (x - s.from.0, y - s.from.1);
                let r2 = dx * dx + dy * dy;
                if r2 < 1e-6 {
                    continue;
                }
                let r = r2.sqrt();
                let bearing_row = (
                    (-dy / r2) / s.bearing_sd,
                    (dx / r2) / s.bearing_sd,
                    wrap(dy.atan2(dx) - s.bearing) / s.bearing_sd,
                );
                let distance_row = s.distance.map(|d| {
                    let sd = DISTANCE_SD * d;
                    (dx / r / sd, dy / r / sd, (r - d) / sd)
                });
                for (j1, j2, res) in std::iter::once(bearing_row).chain(distance_row) {
                    a11 += j1 * j1;
                    a12 += j1 * j2;
                    a22 += j2 * j2;
                    b1 -= j1 * res;
                    b2 -= j2 * res;
                }
            }
            let det = a11 * a22 - a12 * a12;
            if det.abs() < 1e-12 {
                return;
            }
            let (ux, uy) = ((a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det);
            if !(ux.is_finite() && uy.is_finite()) {
                return;
            }
            x += ux;
            y += uy;
            if ux.hypot(uy) < 1e-4 {
                break;
            }
        }
        self.at = (x, y);
    }

    /// How well a sighting fits this track's fix: the bearing's and the
    /// distance's misfit in parts of their gates (`None`: off the bearing gate).
    fn misfit(&self, from: (f64, f64), bearing: f64, distance: f64) -> Option<(f64, f64)> {
        let (dx, dy) = (self.at.0 - from.0, self.at.1 - from.1);
        let r = dx.hypot(dy);
        if r < 0.05 {
            return None;
        }
        let eb = wrap(dy.atan2(dx) - bearing).abs() / GATE_BEARING;
        let er = (distance / r - 1.0).abs() / GATE_DISTANCE;
        (eb < 1.0).then_some((eb, er))
    }
}

/// The tracks of the target's sightings in one episode.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Sightings {
    tracks: Vec<Track>,
    next_id: u64,
}

impl Sightings {
    /// The track a sighting from `from` along `bearing` would join, without
    /// adding it (a box whose place is not trusted enough to move the fix:
    /// cut at a side, partly hidden): the best fit within the gates, else,
    /// with no distance or none fitting, the best on the bearing alone.
    pub fn track_of(&self, from: (f64, f64), bearing: f64, distance: Option<f64>) -> Option<u64> {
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
    pub fn fix_distance(&self, id: u64, from: (f64, f64)) -> Option<f64> {
        let t = self.tracks.iter().find(|t| t.id == id)?;
        t.sightings
            .iter()
            .any(|s| s.distance.is_some())
            .then(|| (t.at.0 - from.0).hypot(t.at.1 - from.1))
    }

    /// Add a sighting from `from` (metres) along `bearing` (radians) of a box
    /// `width` radians wide, estimated `distance` metres away; the track it
    /// joined (or started) and the distance from `from` to the fix of the
    /// object's place. A box `cut` at the top or bottom of the image may show
    /// a sliver of the object only: when its distance does not fit a track
    /// its bearing does, the bearing alone joins that track.
    pub fn add(
        &mut self,
        from: (f64, f64),
        bearing: f64,
        width: f64,
        distance: f64,
        cut: bool,
    ) -> (u64, f64) {
        let mut s = Sighting {
            from,
            bearing,
            distance: Some(distance),
            bearing_sd: BEARING_SD.max(BEARING_SD_PER_WIDTH * width),
        };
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
        let i = match best {
            Some(i) => i,
            None => {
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
                    at: (
                        from.0 + distance * bearing.cos(),
                        from.1 + distance * bearing.sin(),
                    ),
                });
                self.tracks.len() - 1
            }
        };
        let t = &mut self.tracks[i];
        t.sightings.push(s);
        if t.sightings.len() > MAX_SIGHTINGS {
            t.sightings.remove(0);
        }
        t.solve();
        (t.id, (t.at.0 - from.0).hypot(t.at.1 - from.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
            last = s.add(from, dy.atan2(dx), 0.05, 0.8 * true_d, false).1;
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
        let (_, d) = s.add((0.0, 0.0), 0.3, 0.05, 1.7, false);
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
            s.add(from, dy.atan2(dx), 0.05, dx.hypot(dy), false);
        }
        let from = (0.75, 0.0);
        let (dx, dy) = (target.0 - from.0, target.1 - from.1);
        let (_, d) = s.add(from, dy.atan2(dx), 0.01, 8.0, true);
        assert!((d - dx.hypot(dy)).abs() < 0.05, "{d}");
        assert_eq!(s.tracks.len(), 1);
    }

    /// A sighting far off the fix starts a track of its own.
    #[test]
    fn another_object_gets_another_track() {
        let mut s = Sightings::default();
        let (a, _) = s.add((0.0, 0.0), 0.0, 0.05, 2.0, false);
        let (b, d) = s.add((0.0, 0.0), 1.0, 0.05, 3.0, false);
        assert!((d - 3.0).abs() < 1e-6, "{d}");
        assert_eq!(s.tracks.len(), 2);
        assert_ne!(a, b);
        // Seen again from elsewhere: the first object's track, by its id.
        let (a2, _) = s.add((0.5, 0.0), (-0.0f64).atan2(1.5), 0.05, 1.5, false);
        assert_eq!(a2, a);
        assert_eq!(s.track_of((0.0, 0.0), 1.0, None), Some(b));
    }

    /// False detections scattered around do not push the target's track
    /// out: the track seen least makes room.
    #[test]
    fn one_off_tracks_make_room_before_the_target_track() {
        let mut s = Sightings::default();
        let (target, _) = s.add((0.0, 0.0), 0.0, 0.05, 2.0, false);
        s.add((0.25, 0.0), 0.0, 0.05, 1.75, false);
        for k in 0..10 {
            s.add((0.0, 0.0), 0.5 + 0.3 * k as f64, 0.05, 3.0, false);
        }
        assert!(s.tracks.len() <= MAX_TRACKS);
        assert!(s.tracks.iter().any(|t| t.id == target));
    }
}
