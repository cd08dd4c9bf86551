//! The episode loop every policy runs in, and the parallel runner.
//!
//! One loop for all policies: render the ego view, let the policy decide
//! (its perception included: detector and free space are part of the
//! decision time), execute, until a stop or the step limit. The ground truth
//! is read only to score: success (stopped declaring "found" at a success
//! pose), the geodesic distance left to a success pose, whether the target
//! was ever in view.
//!
//! The event time given to policies is the simulated motion time, not the
//! motion plus the measured decision time, so that a run is reproducible
//! (decision time is under 1% of it); `sim_seconds` in the results adds the
//! measured decision time, as docs/design.md defines simulated time.

use crate::policy::{EgoView, EpisodeStart, FreeSpaceSource, Policy, PolicyError, PolicyKind};
use crate::suite::Episode;
use geosem_engine::{Action, Outcome, StopReason};
use geosem_sim::{PieceKind, Sim, StartPose, MIN_VISIBLE_PIXELS};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// How an episode ended, for failure analysis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum EndReason {
    Success,
    /// Declared found where the target does not count as found.
    FalseFound,
    /// Declared not found.
    GaveUp,
    /// Step limit; the target was in view at some point.
    StepLimitSeen,
    /// Step limit; the target was never in view.
    StepLimitNeverSeen,
    /// The policy failed with an error.
    Error,
}

impl EndReason {
    pub fn name(&self) -> &'static str {
        match self {
            EndReason::Success => "success",
            EndReason::FalseFound => "false_found",
            EndReason::GaveUp => "gave_up",
            EndReason::StepLimitSeen => "step_limit_target_seen",
            EndReason::StepLimitNeverSeen => "step_limit_never_seen",
            EndReason::Error => "error",
        }
    }
}

/// One episode of one policy.
#[derive(Debug, Clone)]
pub struct EpisodeRow {
    pub policy: String,
    pub episode: usize,
    /// The suite the episode belongs to.
    pub suite: String,
    pub world: String,
    pub group: String,
    pub target: String,
    pub seed: u64,
    pub start: StartPose,
    pub success: bool,
    pub end: EndReason,
    /// Geodesic lattice distance (m) from the start to the nearest success pose.
    pub shortest: f64,
    pub path_length: f64,
    /// Geodesic lattice distance (m) from the end pose to the nearest success
    /// pose (0 at one; the straight-line distance to the target when no
    /// success pose is reachable from the end).
    pub distance_to_goal: f64,
    /// Whether the target was ever in view (>= MIN_VISIBLE_PIXELS pixels).
    pub target_seen: bool,
    pub steps: u32,
    pub motion_seconds: f64,
    /// Motion plus measured decision time.
    pub sim_seconds: f64,
    /// Per decision, microseconds.
    pub latencies_us: Vec<u32>,
    /// Every action taken, one letter each (see [`action_letter`]): what
    /// makes two runs comparable action for action.
    pub actions: String,
    pub error: Option<String>,
}

/// One letter per action for [`EpisodeRow::actions`]: `F`orward, `B`ackward,
/// rotate `L`eft, rotate `R`ight, `S`top found, `N`ot found.
pub fn action_letter(action: Action) -> char {
    match action {
        Action::Forward => 'F',
        Action::Backward => 'B',
        Action::RotateLeft => 'L',
        Action::RotateRight => 'R',
        Action::Stop(StopReason::Found) => 'S',
        Action::Stop(StopReason::NotFound) => 'N',
    }
}

impl EpisodeRow {
    pub fn spl(&self) -> f64 {
        if self.success {
            self.shortest / self.path_length.max(self.shortest).max(1e-9)
        } else {
            0.0
        }
    }
    /// Progress toward the goal weighted by path efficiency.
    pub fn soft_spl(&self) -> f64 {
        if self.shortest <= 0.0 {
            return if self.success { 1.0 } else { 0.0 };
        }
        let progress = (1.0 - self.distance_to_goal / self.shortest).clamp(0.0, 1.0);
        progress * self.shortest / self.path_length.max(self.shortest)
    }
}

/// Runs one episode with a fresh policy of `kind`.
pub fn run_episode(kind: PolicyKind, episode: &Episode) -> EpisodeRow {
    run_with(kind, kind.build().as_mut(), episode, FreeSpaceSource::Truth)
}

fn run_with(
    kind: PolicyKind,
    policy: &mut dyn Policy,
    episode: &Episode,
    free_space: FreeSpaceSource,
) -> EpisodeRow {
    let world = &*episode.world;
    let mut row = EpisodeRow {
        policy: kind.name().to_string(),
        episode: episode.index,
        suite: episode.suite.clone(),
        world: world.name.clone(),
        group: episode.group.clone(),
        target: episode.target.clone(),
        seed: episode.seed,
        start: episode.start,
        success: false,
        end: EndReason::Error,
        shortest: episode.shortest,
        path_length: 0.0,
        distance_to_goal: episode.shortest,
        target_seen: false,
        steps: 0,
        motion_seconds: 0.0,
        sim_seconds: 0.0,
        latencies_us: Vec::new(),
        actions: String::new(),
        error: None,
    };
    if let Err(e) = drive(policy, episode, free_space, &mut row) {
        row.error = Some(e.to_string());
        row.end = EndReason::Error;
        row.success = false;
    }
    row
}

fn drive(
    policy: &mut dyn Policy,
    episode: &Episode,
    free_space: FreeSpaceSource,
    row: &mut EpisodeRow,
) -> Result<(), PolicyError> {
    let world = &*episode.world;
    let target = episode.target.as_str();
    let mut sim = Sim::new(world, episode.seed)?;
    sim.set_textured(free_space.textured());
    policy.start(&EpisodeStart {
        world,
        target,
        seed: episode.seed,
        free_space,
    })?;
    let target_pieces: Vec<usize> = sim
        .scene()
        .pieces
        .iter()
        .enumerate()
        .filter(|(_, p)| matches!(p.kind, PieceKind::Object(i) if world.counts_as(&world.objects[i].class, target)))
        .map(|(k, _)| k)
        .collect();
    let n_pieces = sim.scene().pieces.len();
    let mut outcome = Outcome::Start;
    let mut stop = None;
    let mut decision_s = 0.0;
    for _ in 0..world.max_steps {
        let frame = sim.render_frame();
        if !row.target_seen {
            let counts = frame.pixel_counts(n_pieces);
            row.target_seen = target_pieces
                .iter()
                .any(|&k| counts[k] >= MIN_VISIBLE_PIXELS);
        }
        let floor_truth = sim.floor_truth(&frame);
        let t0 = Instant::now();
        let action = policy.decide(
            &EgoView {
                image: &frame.image,
                time: sim.sim_time(),
                floor_truth: &floor_truth,
            },
            outcome,
        )?;
        let dt = t0.elapsed();
        decision_s += dt.as_secs_f64();
        row.latencies_us
            .push(dt.as_micros().min(u32::MAX as u128) as u32);
        row.steps += 1;
        row.actions.push(action_letter(action));
        if let Action::Stop(reason) = action {
            stop = Some(reason);
            break;
        }
        outcome = sim.execute(action);
    }
    row.path_length = sim.path_length();
    row.motion_seconds = sim.sim_time();
    row.sim_seconds = sim.sim_time() + decision_s;
    let at_goal = sim.is_success_pose(target);
    row.success = stop == Some(StopReason::Found) && at_goal;
    row.distance_to_goal = if at_goal {
        0.0
    } else {
        sim.shortest_success_path(target)
            .or_else(|| sim.distance_to_target(target).map(f64::from))
            .unwrap_or(episode.shortest)
    };
    row.end = match stop {
        Some(StopReason::Found) if row.success => EndReason::Success,
        Some(StopReason::Found) => EndReason::FalseFound,
        Some(StopReason::NotFound) => EndReason::GaveUp,
        None if row.target_seen => EndReason::StepLimitSeen,
        None => EndReason::StepLimitNeverSeen,
    };
    Ok(())
}

/// Runs every policy on every episode over `jobs` threads; `on_done` is
/// called as each finishes (for a progress bar). Rows come back in policy
/// order, then episode order, whatever the threads did. A policy that
/// learns across episodes runs each world's episodes in suite order on one
/// thread, so its rows too are the same on every run.
pub fn run_suite(
    episodes: &[Episode],
    policies: &[PolicyKind],
    jobs: usize,
    on_done: &(dyn Fn(&EpisodeRow) + Sync),
) -> Vec<EpisodeRow> {
    run_suite_with(episodes, policies, jobs, FreeSpaceSource::Truth, on_done)
}

/// [`run_suite`] with the policies' free floor from `free_space`.
pub fn run_suite_with(
    episodes: &[Episode],
    policies: &[PolicyKind],
    jobs: usize,
    free_space: FreeSpaceSource,
    on_done: &(dyn Fn(&EpisodeRow) + Sync),
) -> Vec<EpisodeRow> {
    // A unit of work: one policy, episodes run in order by one policy
    // instance. Interleave policies so slow ones spread over the run.
    let mut work: Vec<(usize, Vec<usize>)> = Vec::new();
    let mut sequences: Vec<(usize, Vec<usize>)> = Vec::new();
    for (e, episode) in episodes.iter().enumerate() {
        for (p, kind) in policies.iter().enumerate() {
            if !kind.learns_across_episodes() {
                work.push((p, vec![e]));
                continue;
            }
            let world = &episode.world.name;
            match sequences
                .iter_mut()
                .find(|(q, es)| *q == p && episodes[es[0]].world.name == *world)
            {
                Some((_, es)) => es.push(e),
                None => sequences.push((p, vec![e])),
            }
        }
    }
    // Long sequences first, so that they do not end the run alone.
    sequences.sort_by_key(|(_, es)| std::cmp::Reverse(es.len()));
    work.splice(0..0, sequences);
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<EpisodeRow>> = Mutex::new(Vec::new());
    let jobs = jobs.clamp(1, work.len().max(1));
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some((p, es)) = work.get(k) else { break };
                let kind = policies[*p];
                let mut policy = kind.build();
                let mut rows = Vec::with_capacity(es.len());
                for &e in es {
                    let row = run_with(kind, policy.as_mut(), &episodes[e], free_space);
                    on_done(&row);
                    rows.push(row);
                }
                if let Ok(mut r) = results.lock() {
                    r.extend(rows);
                }
            });
        }
    });
    let mut rows: Vec<EpisodeRow> = results.into_inner().unwrap_or_else(|e| e.into_inner());
    let order = |r: &EpisodeRow| {
        (
            policies
                .iter()
                .position(|p| p.name() == r.policy)
                .unwrap_or(usize::MAX),
            r.episode,
        )
    };
    rows.sort_by_key(order);
    rows
}

/// `f` over `items` on `jobs` threads, results in item order.
pub fn par_map<T: Sync, R: Send>(items: &[T], jobs: usize, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let out: Mutex<Vec<Option<R>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..jobs.clamp(1, items.len().max(1)) {
            s.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(item) = items.get(k) else { break };
                let r = f(item);
                if let Ok(mut o) = out.lock() {
                    o[k] = Some(r);
                }
            });
        }
    });
    out.into_inner()
        .unwrap_or_else(|e| e.into_inner())
        .into_iter()
        .flatten()
        .collect()
}

/// A progress bar on stderr for `total` episodes (hidden when stderr is not
/// a terminal), with the running success count in its message.
pub fn progress_bar(total: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total);
    let style = indicatif::ProgressStyle::with_template(
        "{elapsed_precise} [{bar:40}] {pos}/{len} episodes ({per_sec}, eta {eta}) {msg}",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
    .progress_chars("=> ");
    bar.set_style(style);
    bar
}
