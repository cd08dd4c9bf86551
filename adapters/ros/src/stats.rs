//! Counters the node keeps (and publishes in its status): what came in, what
//! was used, what was dropped and why.

use serde::Serialize;
use std::sync::atomic::{AtomicU64, Ordering};

/// Live counters, shared between the node's threads.
#[derive(Debug, Default)]
pub struct NodeStats {
    /// Image messages received (good or bad).
    pub frames_received: AtomicU64,
    /// Frames given to the brain.
    pub frames_used: AtomicU64,
    /// Frames that arrived while a decision (and its motion) was running.
    pub frames_dropped_busy: AtomicU64,
    /// Frames replaced by a newer one before the brain took them.
    pub frames_superseded: AtomicU64,
    /// Frames that arrived with no goal active.
    pub frames_idle: AtomicU64,
    /// Image messages rejected (encoding, size, step, data length, CDR).
    pub bad_messages: AtomicU64,
    pub decisions: AtomicU64,
    pub twists_published: AtomicU64,
    /// Actions whose `moved` / `blocked` report did not come within
    /// `outcome_timeout_s`.
    pub outcomes_missed: AtomicU64,
    /// Steps ended by the odometry (moved, or blocked without progress).
    pub steps_on_odometry: AtomicU64,
    /// Steps driven by time (no odometry yet).
    pub steps_timed: AtomicU64,
    /// Steps the odometry showed no progress for (`odom_timeout_s`).
    pub steps_no_progress: AtomicU64,
}

/// A copy of the counters at one moment.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct StatsSnapshot {
    pub frames_received: u64,
    pub frames_used: u64,
    pub frames_dropped_busy: u64,
    pub frames_superseded: u64,
    pub frames_idle: u64,
    pub bad_messages: u64,
    pub decisions: u64,
    pub twists_published: u64,
    pub outcomes_missed: u64,
    pub steps_on_odometry: u64,
    pub steps_timed: u64,
    pub steps_no_progress: u64,
}

impl NodeStats {
    pub(crate) fn inc(c: &AtomicU64) {
        c.fetch_add(1, Ordering::Relaxed);
    }
    pub fn snapshot(&self) -> StatsSnapshot {
        let g = |c: &AtomicU64| c.load(Ordering::Relaxed);
        StatsSnapshot {
            frames_received: g(&self.frames_received),
            frames_used: g(&self.frames_used),
            frames_dropped_busy: g(&self.frames_dropped_busy),
            frames_superseded: g(&self.frames_superseded),
            frames_idle: g(&self.frames_idle),
            bad_messages: g(&self.bad_messages),
            decisions: g(&self.decisions),
            twists_published: g(&self.twists_published),
            outcomes_missed: g(&self.outcomes_missed),
            steps_on_odometry: g(&self.steps_on_odometry),
            steps_timed: g(&self.steps_timed),
            steps_no_progress: g(&self.steps_no_progress),
        }
    }
}
