//! Every policy through the simulator's one episode loop
//! ([`geosem_sim::drive`]), scored by its metrics ([`geosem_sim::metrics`]),
//! and the parallel runner.
//!
//! The event time given to policies is the simulated motion time
//! ([`Clock::Motion`]), not the motion plus the measured decision time, so
//! that a run is reproducible (decision time is under 1% of it);
//! `sim_seconds` in the results adds the measured decision time, as
//! docs/design.md defines simulated time.

use crate::policy::{EgoView, EpisodeStart, FreeSpaceSource, Policy, PolicyError, PolicyKind};
use crate::suite::Episode;
use geosem_engine::{Action, Outcome, ParamFile, StopReason};
use geosem_sim::{metrics, Clock, Decided, DriveOptions, Driver, Sim, StartPose};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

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
    /// Every action taken, one letter each (see `action_letter`): what
    /// makes two runs comparable action for action.
    pub actions: String,
    pub error: Option<String>,
}

/// One letter per action for [`EpisodeRow::actions`]: `F`orward, `B`ackward,
/// rotate `L`eft, rotate `R`ight, `S`top found, `N`ot found.
pub(crate) fn action_letter(action: Action) -> char {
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
    /// Success weighted by path length ([`metrics::spl`]).
    pub fn spl(&self) -> f64 {
        metrics::spl(self.success, Some(self.shortest), self.path_length)
    }
    /// Progress toward the goal weighted by path efficiency
    /// ([`metrics::soft_spl`]).
    pub fn soft_spl(&self) -> f64 {
        metrics::soft_spl(
            self.success,
            Some(self.shortest),
            Some(self.distance_to_goal),
            self.path_length,
        )
    }
}

/// What every policy of a run is given besides the episode: where its
/// free floor comes from and the parameters it reads. The default is a
/// plain run: the simulator's floor, the parameters built in.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// `--free-space`.
    pub free_space: FreeSpaceSource,
    /// `--params` (or the checkout's rules/params.yaml); `None`: the
    /// parameters built in.
    pub params: Option<ParamFile>,
}

/// Runs one episode with a fresh policy of `kind`.
pub fn run_policy(kind: PolicyKind, episode: &Episode) -> EpisodeRow {
    run_with(kind, kind.build().as_mut(), episode, &RunOptions::default())
}

fn run_with(
    kind: PolicyKind,
    policy: &mut dyn Policy,
    episode: &Episode,
    options: &RunOptions,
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
    if let Err(e) = drive(policy, episode, options, &mut row) {
        row.error = Some(e.to_string());
        row.end = EndReason::Error;
        row.success = false;
    }
    row
}

/// A policy as the loop's [`Driver`].
struct Driving<'a>(&'a mut dyn Policy);

impl Driver for Driving<'_> {
    type Decision = Action;
    type Error = PolicyError;

    fn decide(
        &mut self,
        view: &EgoView<'_>,
        outcome: Outcome,
    ) -> Result<Decided<Action>, PolicyError> {
        Ok(Decided {
            decision: self.0.decide(view, outcome)?,
            engine_time: None,
        })
    }
}

/// Runs the episode, filling `row` as it goes: the steps taken so far stay
/// in it when the policy fails.
fn drive(
    policy: &mut dyn Policy,
    episode: &Episode,
    options: &RunOptions,
    row: &mut EpisodeRow,
) -> Result<(), PolicyError> {
    let world = &*episode.world;
    let target = episode.target.as_str();
    let mut sim = Sim::new(world, episode.seed)?;
    sim.set_textured(options.free_space.textured());
    policy.start(&EpisodeStart {
        world,
        target,
        seed: episode.seed,
        free_space: options.free_space,
        params: options.params.as_ref(),
    })?;
    let options = DriveOptions {
        target: target.to_string(),
        max_steps: None,
        shortest: Some(episode.shortest),
        clock: Clock::Motion,
    };
    let result = geosem_sim::drive(&mut sim, &options, &mut Driving(policy), |r| {
        row.latencies_us
            .push(r.decision_time.as_micros().min(u32::MAX as u128) as u32);
        row.steps += 1;
        row.actions.push(action_letter(r.decision));
    });
    let result = match result {
        Ok(r) => r,
        Err(aborted) => {
            row.target_seen = aborted.target_seen;
            return Err(aborted.error);
        }
    };
    row.target_seen = result.target_seen;
    row.path_length = result.path_length;
    row.motion_seconds = result.motion_time;
    row.sim_seconds = result.sim_time;
    row.success = result.success;
    row.distance_to_goal = result.distance_to_goal.unwrap_or(episode.shortest);
    row.end = if result.declared_found {
        if result.success {
            EndReason::Success
        } else {
            EndReason::FalseFound
        }
    } else if result.declared_not_found {
        EndReason::GaveUp
    } else if result.target_seen {
        EndReason::StepLimitSeen
    } else {
        EndReason::StepLimitNeverSeen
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
    run_suite_with(episodes, policies, jobs, &RunOptions::default(), on_done)
}

/// [`run_suite`] with the policies' free floor and parameters of `options`.
pub fn run_suite_with(
    episodes: &[Episode],
    policies: &[PolicyKind],
    jobs: usize,
    options: &RunOptions,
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
                    let row = run_with(kind, policy.as_mut(), &episodes[e], options);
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
pub(crate) fn par_map<T: Sync, R: Send>(
    items: &[T],
    jobs: usize,
    f: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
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
