//! Whatever a detector or a free-space estimator hands the engine (boxes
//! with NaN or infinite corners, boxes outside the image, confidences out of
//! range, a zero-sized image, floor readings that are NaN, negative or
//! huge), a decision is an action with a reason or a typed error, never a
//! panic; and a frame of nonsense does not stop the next good frame from
//! being decided.

#[path = "../../tests/support/mutate.rs"]
mod mutate;

use geosem_engine::{Action, BBox, Detection, Engine, FreeSpace, Observation, Outcome};
use mutate::Mutator;
use std::panic::{catch_unwind, AssertUnwindSafe};

const CLASSES: [&str; 6] = ["Cup", "Mug", "DiningTable", "Chair", "Door", "NoSuchClass"];

/// A number that is now and then NaN, infinite, negative or huge.
fn wild(m: &mut Mutator, scale: f64) -> f32 {
    match m.below(12) {
        0 => f32::NAN,
        1 => f32::INFINITY,
        2 => f32::NEG_INFINITY,
        3 => -(m.unit() * scale) as f32,
        4 => (m.unit() * 1e9) as f32,
        5 => 0.0,
        _ => (m.unit() * scale) as f32,
    }
}

fn nonsense(m: &mut Mutator, t: f64) -> (Observation, Vec<f32>) {
    let detections = (0..m.below(8))
        .map(|_| Detection {
            class: CLASSES[m.below(CLASSES.len())].to_string(),
            confidence: wild(m, 1.2),
            bbox: BBox {
                x0: wild(m, 330.0),
                y0: wild(m, 250.0),
                x1: wild(m, 330.0),
                y1: wild(m, 250.0),
            },
        })
        .collect();
    let image_size = match m.below(8) {
        0 => (0, 0),
        1 => (1, u32::MAX),
        _ => (320, 240),
    };
    let floor = (0..[0, 1, 80, 320][m.below(4)])
        .map(|_| wild(m, 4.0))
        .collect();
    let per_area = (0..m.below(5)).map(|_| wild(m, 4.0)).collect();
    let time = if m.below(10) == 0 { f64::NAN } else { t };
    (
        Observation {
            time,
            image_size,
            detections,
            free_space: FreeSpace { per_area },
        },
        floor,
    )
}

#[test]
fn nonsense_frames_give_a_decision_or_an_error_never_a_panic() {
    let mut m = Mutator::new(5);
    let mut engine = Engine::with_defaults("Cup").unwrap();
    engine.set_learn_online(false);
    let mut outcome = Outcome::Start;
    let mut decided = 0;
    for step in 0..300 {
        let (obs, floor) = nonsense(&mut m, step as f64 * 0.5);
        let r = catch_unwind(AssertUnwindSafe(|| {
            engine.decide_with_floor(&obs, &floor, outcome)
        }))
        .unwrap_or_else(|_| panic!("step {step} panicked on {obs:?} with floor {floor:?}"));
        if let Ok(d) = r {
            decided += 1;
            assert!(
                !d.rule.is_empty() && !d.to_string().is_empty(),
                "step {step}: no reason"
            );
            if let Action::Stop(_) = d.action {
                engine = Engine::with_defaults("Cup").unwrap();
                engine.set_learn_online(false);
                outcome = Outcome::Start;
                continue;
            }
        }
        outcome = [Outcome::Moved, Outcome::Blocked][m.below(2)];
    }
    assert!(decided > 150, "only {decided} of 300 frames decided");
    // A good frame after all that: the cup right ahead is taken for the
    // target (approached; a stop needs it confirmed over frames from two
    // poses, which one still picture cannot give).
    let good = Observation {
        time: 1000.0,
        image_size: (320, 240),
        detections: vec![Detection {
            class: "Cup".into(),
            confidence: 0.9,
            bbox: BBox::new(120.0, 80.0, 200.0, 200.0),
        }],
        free_space: FreeSpace {
            per_area: vec![1.0, 1.0, 1.0],
        },
    };
    let d = engine.decide(&good, Outcome::Moved).unwrap();
    assert!(
        d.rule == "target_found" || d.rule.starts_with("approach_target"),
        "{d}"
    );
}
