//! The perception boundary: the [`Detector`] trait that turns an RGB image
//! into detections, the [`FreeSpaceEstimator`] that reads free space from the
//! same image, and the paper's detector chain (a fast primary detector, and a
//! more robust fallback run only when the primary finds nothing), and
//! [`Perception`], which runs both on a camera image.

use crate::scene::SceneLayout;
use crate::types::{Detection, FreeSpace, Observation, RgbImage};

/// Why a detector could not process a frame.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DetectError {
    #[error("image is {width}x{height}, but the detector needs at least {min_width}x{min_height}")]
    ImageTooSmall {
        width: u32,
        height: u32,
        min_width: u32,
        min_height: u32,
    },
    #[error("detector {detector} failed: {message}")]
    Backend { detector: String, message: String },
}

/// Image in, detections out. Implemented by the simulator's colour-key
/// detector and by the ONNX detector. `&mut self` lets an implementation
/// keep scratch buffers between frames.
pub trait Detector: Send {
    /// A short name for logs and explanations (`colour-key`, `yolox-nano`).
    fn name(&self) -> &str;
    /// Detections in the image, classes already mapped to ontology classes.
    fn detect(&mut self, image: &RgbImage) -> Result<Vec<Detection>, DetectError>;
}

/// Free space from the RGB image alone (see the simulator's floor-boundary
/// estimator for the ground-plane geometry and its limits).
pub trait FreeSpaceEstimator: Send {
    fn estimate(&self, image: &RgbImage, layout: &SceneLayout) -> FreeSpace;
    /// Free floor per image column, metres along the column's bearing (0:
    /// no floor visible at the bottom, INFINITY: open floor), left to right;
    /// empty when the estimator cannot tell (the engine then keeps no floor
    /// grid).
    fn columns(&self, _image: &RgbImage) -> Vec<f32> {
        Vec::new()
    }
}

/// The paper's chain: run `primary`; when it finds nothing, run `fallback`.
pub struct DetectorChain {
    primary: Box<dyn Detector>,
    fallback: Option<Box<dyn Detector>>,
    name: String,
    /// How many frames went to the fallback.
    pub fallback_runs: u64,
}

impl DetectorChain {
    pub fn new(primary: Box<dyn Detector>, fallback: Option<Box<dyn Detector>>) -> Self {
        let name = match &fallback {
            Some(f) => format!("{} -> {}", primary.name(), f.name()),
            None => primary.name().to_string(),
        };
        DetectorChain {
            primary,
            fallback,
            name,
            fallback_runs: 0,
        }
    }
}

impl Detector for DetectorChain {
    fn name(&self) -> &str {
        &self.name
    }
    fn detect(&mut self, image: &RgbImage) -> Result<Vec<Detection>, DetectError> {
        let found = self.primary.detect(image)?;
        if !found.is_empty() {
            return Ok(found);
        }
        match &mut self.fallback {
            Some(fallback) => {
                self.fallback_runs += 1;
                fallback.detect(image)
            }
            None => Ok(found),
        }
    }
}

/// Image to observation: the detector, the free-space estimator and the layout.
pub struct Perception {
    pub detector: Box<dyn Detector>,
    pub free_space: Box<dyn FreeSpaceEstimator>,
    pub layout: SceneLayout,
}

impl Perception {
    pub fn new(
        detector: Box<dyn Detector>,
        free_space: Box<dyn FreeSpaceEstimator>,
        layout: SceneLayout,
    ) -> Self {
        Perception {
            detector,
            free_space,
            layout,
        }
    }

    /// [`Perception::observe`] plus the free floor per image column (for
    /// [`crate::Engine::decide_with_floor`]).
    pub fn observe_floor(
        &mut self,
        image: &RgbImage,
        time: f64,
    ) -> Result<(Observation, Vec<f32>), DetectError> {
        let obs = self.observe(image, time)?;
        Ok((obs, self.free_space.columns(image)))
    }

    pub fn observe(&mut self, image: &RgbImage, time: f64) -> Result<Observation, DetectError> {
        let detections = self.detector.detect(image)?;
        let free_space = self.free_space.estimate(image, &self.layout);
        Ok(Observation {
            time,
            image_size: image.dimensions(),
            detections,
            free_space,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::types::BBox;

    struct Fixed(&'static str, Vec<Detection>);
    impl Detector for Fixed {
        fn name(&self) -> &str {
            self.0
        }
        fn detect(&mut self, _: &RgbImage) -> Result<Vec<Detection>, DetectError> {
            Ok(self.1.clone())
        }
    }

    fn cup() -> Detection {
        Detection {
            class: "Cup".into(),
            confidence: 0.9,
            bbox: BBox::new(0.0, 0.0, 4.0, 4.0),
        }
    }

    #[test]
    fn fallback_runs_only_when_primary_finds_nothing() {
        let img = RgbImage::new(8, 8);
        let mut chain = DetectorChain::new(
            Box::new(Fixed("a", vec![])),
            Some(Box::new(Fixed("b", vec![cup()]))),
        );
        assert_eq!(chain.detect(&img).unwrap(), vec![cup()]);
        assert_eq!(chain.fallback_runs, 1);
        let mut chain = DetectorChain::new(
            Box::new(Fixed("a", vec![cup()])),
            Some(Box::new(Fixed("b", vec![]))),
        );
        assert_eq!(chain.detect(&img).unwrap(), vec![cup()]);
        assert_eq!(chain.fallback_runs, 0);
        assert_eq!(chain.name(), "a -> b");
    }
}
