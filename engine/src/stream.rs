//! Stream state between frames: the frame filter (newest frame wins,
//! frames that arrive while a decision runs are dropped and counted; the ROS
//! node's camera goes through it) and an event-time window of the frames in
//! which the target was seen (with the pose they were seen from and the
//! track of [`crate::sightings`] each sighting joined). The rules see one consistent
//! snapshot per decision, the window as `recent_sighting` facts (how many
//! frames ago, which track, from which pose), and confirm a target over the
//! stream from them; what accumulates over time lives here and in the
//! GeoSem map.

use std::collections::VecDeque;

/// Newest-wins frame slot. A producer (camera callback) `offer`s frames; the
/// decision loop `take`s the newest when it is ready. Every frame replaced
/// or cleared before it was taken is counted as dropped.
#[derive(Debug)]
pub struct FrameFilter<T> {
    slot: Option<T>,
    busy: bool,
    /// [`FrameFilter::dropping_while_busy`].
    drop_while_busy: bool,
    received: u64,
    dropped: u64,
    processed: u64,
}

impl<T> Default for FrameFilter<T> {
    fn default() -> Self {
        FrameFilter {
            slot: None,
            busy: false,
            drop_while_busy: false,
            received: 0,
            dropped: 0,
            processed: 0,
        }
    }
}

/// What [`FrameFilter::offer`] did with a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Offered {
    /// It waits to be taken.
    Waiting,
    /// It waits to be taken; the frame that waited before it was dropped.
    Superseded,
    /// Dropped: a decision runs and the filter drops what arrives meanwhile
    /// ([`FrameFilter::dropping_while_busy`]).
    DroppedBusy,
}

/// Counters of a [`FrameFilter`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FilterStats {
    pub received: u64,
    pub dropped: u64,
    pub processed: u64,
}

impl<T> FrameFilter<T> {
    pub fn new() -> Self {
        Self::default()
    }

    /// A filter that also drops every frame offered while a decision runs
    /// (between `take` and `done`), so the next decision sees a frame that
    /// came after it: a robot whose decision moves the camera must not
    /// decide on a view taken during the motion.
    pub fn dropping_while_busy() -> Self {
        FrameFilter {
            drop_while_busy: true,
            ..Self::default()
        }
    }

    /// A new frame arrived. When an untaken frame waits, the older one is
    /// dropped; while a decision runs, a filter
    /// [`FrameFilter::dropping_while_busy`] drops the new one.
    pub fn offer(&mut self, frame: T) -> Offered {
        self.received += 1;
        if self.busy && self.drop_while_busy {
            self.dropped += 1;
            return Offered::DroppedBusy;
        }
        if self.slot.replace(frame).is_some() {
            self.dropped += 1;
            return Offered::Superseded;
        }
        Offered::Waiting
    }

    /// Drop the frame that waits, if any (counted as dropped): what came
    /// before, say, a new goal is not the view to decide on.
    pub fn clear(&mut self) {
        if self.slot.take().is_some() {
            self.dropped += 1;
        }
    }

    /// Take the newest frame if the decision loop is idle.
    pub fn take(&mut self) -> Option<T> {
        if self.busy {
            return None;
        }
        let f = self.slot.take()?;
        self.busy = true;
        self.processed += 1;
        Some(f)
    }

    /// The decision for the taken frame is done.
    pub fn done(&mut self) {
        self.busy = false;
    }

    pub fn is_busy(&self) -> bool {
        self.busy
    }

    pub fn stats(&self) -> FilterStats {
        FilterStats {
            received: self.received,
            dropped: self.dropped,
            processed: self.processed,
        }
    }
}

const MAX_FRAMES: usize = 256;

/// One frame of the window: when, from where (map cell and heading), and
/// the target tracks seen in it.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowFrame {
    pub time: f64,
    pub pose: (i32, i32, u8),
    pub tracks: Vec<u64>,
}

/// A sighting of the window as the rules see it: `frames_ago` (0: this
/// frame), the track, and the pose as a small number (the same number for
/// the same cell and heading within one snapshot).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RecentSighting {
    pub frames_ago: i64,
    pub track: i64,
    pub pose: i64,
}

/// The frames of the last `length` seconds of event time (at most 256),
/// each with the target tracks seen in it.
#[derive(Debug, Clone)]
pub struct DetectionWindow {
    length: f64,
    newest: f64,
    frames: VecDeque<WindowFrame>,
}

impl DetectionWindow {
    pub fn new(length: f64) -> Self {
        DetectionWindow {
            length,
            newest: f64::NEG_INFINITY,
            frames: VecDeque::new(),
        }
    }

    /// Add a frame seen from `pose` at event time `t` in which the target
    /// tracks `tracks` were seen (none: the frame counts, the target was not
    /// in it). Frames that fell out of the window are dropped.
    pub fn push_frame(&mut self, t: f64, pose: (i32, i32, u8), tracks: &[u64]) {
        self.newest = self.newest.max(t);
        let mut tracks = tracks.to_vec();
        tracks.sort_unstable();
        tracks.dedup();
        self.frames.push_back(WindowFrame {
            time: t,
            pose,
            tracks,
        });
        self.expire();
    }

    /// The frames of the window, newest first.
    pub fn frames(&self) -> impl Iterator<Item = &WindowFrame> {
        self.frames.iter().rev()
    }

    /// Every sighting of the window, newest frame first.
    pub fn recent_sightings(&self) -> Vec<RecentSighting> {
        self.recent().0
    }

    /// Every frame of the window as (frames ago, pose), newest first, poses
    /// numbered as in [`DetectionWindow::recent_sightings`].
    pub fn recent_frames(&self) -> Vec<(i64, i64)> {
        self.recent().1
    }

    /// Both of the above from one walk of the window: the poses numbered
    /// in the order they first appear, newest frame first.
    pub fn recent(&self) -> (Vec<RecentSighting>, Vec<(i64, i64)>) {
        let mut poses: std::collections::HashMap<(i32, i32, u8), usize> = Default::default();
        let mut out = Vec::new();
        let mut frames = Vec::new();
        for (age, f) in self.frames().enumerate() {
            let next = poses.len();
            let pose = *poses.entry(f.pose).or_insert(next);
            frames.push((age as i64, pose as i64));
            for &t in &f.tracks {
                out.push(RecentSighting {
                    frames_ago: age as i64,
                    track: t as i64,
                    pose: pose as i64,
                });
            }
        }
        (out, frames)
    }

    fn expire(&mut self) {
        let newest = self.newest;
        let length = self.length;
        self.frames.retain(|f| newest - f.time <= length);
        // A stalled clock must not grow the window without bound.
        while self.frames.len() > MAX_FRAMES {
            self.frames.pop_front();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn newest_frame_wins_and_drops_are_counted() {
        let mut f = FrameFilter::new();
        f.offer(1);
        f.offer(2);
        assert_eq!(f.take(), Some(2));
        f.offer(3); // arrives while deciding
        f.offer(4);
        assert_eq!(f.take(), None, "busy: no frame until done");
        f.done();
        assert_eq!(f.take(), Some(4));
        assert_eq!(
            f.stats(),
            FilterStats {
                received: 4,
                dropped: 2,
                processed: 2
            }
        );
    }

    #[test]
    fn a_filter_dropping_while_busy_gives_the_first_frame_after_the_decision() {
        let mut f = FrameFilter::dropping_while_busy();
        assert_eq!(f.offer(1), Offered::Waiting);
        assert_eq!(f.offer(2), Offered::Superseded);
        assert_eq!(f.take(), Some(2));
        // Frames of the motion the decision commanded: not the view after it.
        assert_eq!(f.offer(3), Offered::DroppedBusy);
        assert_eq!(f.offer(4), Offered::DroppedBusy);
        f.done();
        assert_eq!(f.take(), None, "nothing that came during the decision");
        assert_eq!(f.offer(5), Offered::Waiting);
        assert_eq!(f.take(), Some(5));
        assert_eq!(
            f.stats(),
            FilterStats {
                received: 5,
                dropped: 3,
                processed: 2
            }
        );
    }

    #[test]
    fn a_cleared_frame_is_never_taken_and_counts_as_dropped() {
        let mut f = FrameFilter::new();
        f.clear();
        assert_eq!(f.stats().dropped, 0, "nothing waited");
        f.offer(1);
        f.clear();
        assert_eq!(f.take(), None);
        assert_eq!(f.offer(2), Offered::Waiting, "the slot is empty again");
        assert_eq!(f.take(), Some(2));
        assert_eq!(
            f.stats(),
            FilterStats {
                received: 2,
                dropped: 1,
                processed: 1
            }
        );
    }

    #[test]
    fn frames_expire_by_event_time_and_poses_are_numbered_per_snapshot() {
        let mut w = DetectionWindow::new(2.0);
        w.push_frame(0.0, (0, 0, 0), &[7]);
        w.push_frame(0.5, (0, 0, 1), &[]);
        w.push_frame(1.0, (1, 0, 1), &[7, 7, 9]);
        w.push_frame(1.5, (0, 0, 0), &[7]);
        let r = w.recent_sightings();
        let rows: Vec<(i64, i64, i64)> =
            r.iter().map(|s| (s.frames_ago, s.track, s.pose)).collect();
        // Newest first; the pose of 1.5 s and of 0 s is one pose.
        assert_eq!(rows, vec![(0, 7, 0), (1, 7, 1), (1, 9, 1), (3, 7, 0)]);
        w.push_frame(2.6, (2, 0, 1), &[]);
        let r = w.recent_sightings();
        assert!(
            r.iter().all(|s| s.frames_ago <= 2),
            "the frames of 0 and 0.5 s fell out: {r:?}"
        );
        assert_eq!(w.frames().count(), 3);
    }

    #[test]
    fn frames_without_the_target_carry_the_pose_numbers_of_the_sightings() {
        let mut w = DetectionWindow::new(10.0);
        w.push_frame(0.0, (0, 0, 0), &[7]);
        w.push_frame(0.5, (0, -1, 0), &[]);
        w.push_frame(1.0, (0, 0, 0), &[7]);
        let frames = w.recent_frames();
        assert_eq!(frames, vec![(0, 0), (1, 1), (2, 0)]);
        let poses: Vec<i64> = w.recent_sightings().iter().map(|s| s.pose).collect();
        assert_eq!(poses, vec![0, 0], "both sightings from the pose of frame 0");
    }
}
