//! The simulator as an episode source of the viewer: [`SimFeed::on_step`]
//! goes in `run_episode`'s step callback, follows the episode on a
//! [`Replay`] (the same frames and detections the robot had) and pushes
//! each step to the [`Hub`] as it happens.

use crate::view::{EpisodeEnd, EpisodeHeader, Hub, ViewStep};
use geosem_sim::{
    top_down_map, EpisodeOptions, EpisodeResult, Overlay, Replay, SimError, StepRecord, World,
};
use std::time::Duration;

/// Follows one simulated episode for the viewer.
pub struct SimFeed {
    hub: Hub,
    replay: Replay,
    /// Pause after each step so people can follow a live run.
    delay: Duration,
    /// Decision seconds so far: simulated time is motion plus decisions.
    decided: f64,
    failed: Option<String>,
}

impl SimFeed {
    /// Begins the episode on the hub: header, and the world's map (rooms,
    /// labels, target ringed) as backdrop.
    pub fn new(
        hub: Hub,
        world: &World,
        target: &str,
        options: &EpisodeOptions,
        delay: Duration,
    ) -> Result<SimFeed, SimError> {
        let mut world = world.clone();
        world.kinds.insert(
            target.to_string(),
            geosem_engine::classes_counting_as(target),
        );
        let replay = Replay::new(&world, options.seed, options.detector.clone())?;
        let sim = replay.sim();
        let overlay = Overlay {
            target: Some(target.to_string()),
            ..Overlay::default()
        };
        // About 640 pixels across, as the ego view beside it.
        let (lo, hi) = sim.world().bounds();
        let span = (hi.x - lo.x + 1.0).max(1.0);
        let px_per_m = (640.0 / span).clamp(10.0, 90.0);
        let (map, transform) =
            top_down_map(sim.world(), sim.scene(), sim.palette(), &overlay, px_per_m);
        let (x, y, yaw) = sim.pose();
        hub.begin(
            EpisodeHeader {
                source: "sim".into(),
                world: Some(world.name.clone()),
                target: target.to_string(),
                image: world.camera.image,
                start: [x, y, yaw],
                max_steps: Some(options.max_steps.unwrap_or(world.max_steps)),
                map: Some(transform),
            },
            Some(&map),
        );
        Ok(SimFeed {
            hub,
            replay,
            delay,
            decided: 0.0,
            failed: None,
        })
    }

    /// The episode's step callback.
    pub fn on_step(&mut self, r: &StepRecord) {
        let (x, y, yaw) = self.replay.sim().pose();
        let at = [x, y, yaw];
        let view = self.replay.view();
        self.replay.execute(r.decision.action);
        self.decided += r.decision_time.as_secs_f64();
        let (image, detections) = match view {
            Ok(v) => v,
            Err(e) => {
                // The episode's own detector succeeded on this frame; a
                // replay that fails is reported once, and the episode goes on.
                self.failed
                    .get_or_insert_with(|| format!("step {}: {e}", r.step));
                return;
            }
        };
        let step = ViewStep::from_decision(
            r.step,
            &r.decision,
            &detections,
            r.outcome,
            at,
            [r.pose.0, r.pose.1, r.pose.2],
            self.replay.sim().sim_time() + self.decided,
        );
        self.hub.push(step, &image);
        if !self.delay.is_zero() {
            std::thread::sleep(self.delay);
        }
    }

    /// Ends the episode on the hub with its score.
    pub fn finish(&self, result: &EpisodeResult) {
        let verdict = if result.success {
            "FOUND".to_string()
        } else if result.declared_found {
            "declared found, but the target is not in view within the success distance".into()
        } else if result.declared_not_found {
            "not found (the robot gave up)".into()
        } else {
            "step limit reached".into()
        };
        self.hub.finish(EpisodeEnd {
            declared_found: result.declared_found,
            success: Some(result.success),
            steps: result.steps,
            spl: Some(result.spl()),
            time: result.sim_time,
            verdict,
        });
    }

    /// Why the replay could not follow the episode, if it could not.
    pub fn error(&self) -> Option<&str> {
        self.failed.as_deref()
    }
}
