//! An episode's frames after the fact (or beside it, live): a fresh
//! simulator drives the same actions and a fresh colour-key detector with
//! the same options sees the same frames in the same order, so each step's
//! ego view and detections come back exactly as the robot had them. What
//! pictures and viewers need, without the episode loop keeping every image.

use crate::{ColourKeyDetector, ColourKeyOptions, Sim, SimError, World};
use geosem_engine::{Action, DetectError, Detection, Detector, Outcome, RgbImage};

/// A simulator and detector that follow an episode step by step.
pub struct Replay {
    sim: Sim,
    detector: ColourKeyDetector,
}

impl Replay {
    /// At the world's start, as the episode with this seed and detector began.
    pub fn new(world: &World, seed: u64, detector: ColourKeyOptions) -> Result<Replay, SimError> {
        let sim = Sim::new(world, seed)?;
        let detector = sim.detector(detector);
        Ok(Replay { sim, detector })
    }

    /// The ego view at the current pose and what the detector reports in
    /// it. Call it once per step, before [`Replay::execute`]: a noisy
    /// detector draws its noise frame by frame, as in the episode.
    pub fn view(&mut self) -> Result<(RgbImage, Vec<Detection>), DetectError> {
        let image = self.sim.render();
        let detections = self.detector.detect(&image)?;
        Ok((image, detections))
    }

    /// Carries out the step's action (a stop does not move).
    pub fn execute(&mut self, action: Action) -> Outcome {
        if action.is_stop() {
            Outcome::Moved
        } else {
            self.sim.execute(action)
        }
    }

    pub fn sim(&self) -> &Sim {
        &self.sim
    }
}
