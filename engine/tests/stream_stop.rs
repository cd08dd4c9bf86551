//! The stop is confirmed over the stream: a target detection ends an
//! episode only when its track (a consistent position) was seen in
//! `confirm_k` of the last `confirm_n` frames from `confirm_poses` poses.

use geosem_engine::{Action, BBox, Detection, Engine, FreeSpace, Observation, Outcome};

/// A frame of a 640x480, 70 degree camera with a cup straight ahead,
/// `distance` metres away (its box from the cup's apparent size).
fn cup_ahead(engine: &Engine, time: f64, distance: f64) -> Observation {
    let [across, up] = engine.apparent_size("Cup").unwrap();
    let focal = 320.0 / 35f64.to_radians().tan();
    let (w, h) = (
        (focal * across / distance) as f32,
        (focal * up / distance) as f32,
    );
    Observation {
        time,
        image_size: (640, 480),
        detections: vec![Detection {
            class: "Cup".into(),
            confidence: 0.9,
            bbox: BBox::new(
                320.0 - w / 2.0,
                280.0 - h / 2.0,
                320.0 + w / 2.0,
                280.0 + h / 2.0,
            ),
        }],
        free_space: FreeSpace {
            per_area: vec![3.0, 3.0, 3.0],
        },
    }
}

fn empty(time: f64) -> Observation {
    Observation {
        time,
        image_size: (640, 480),
        detections: vec![],
        free_space: FreeSpace {
            per_area: vec![3.0, 3.0, 3.0],
        },
    }
}

#[test]
fn a_single_frame_sighting_of_a_close_target_does_not_stop() {
    let mut engine = Engine::with_defaults("Cup").unwrap();
    let d = engine
        .decide(&cup_ahead(&engine, 0.0, 0.8), Outcome::Start)
        .unwrap();
    assert!(!matches!(d.action, Action::Stop(_)), "{d}");
    // It was a false detection: gone in the next frames, no stop either.
    for k in 1..6 {
        let d = engine
            .decide(&empty(k as f64 * 0.5), Outcome::Moved)
            .unwrap();
        assert!(!matches!(d.action, Action::Stop(_)), "frame {k}: {d}");
    }
}

#[test]
fn a_target_seen_while_driving_up_to_it_is_confirmed_and_found() {
    let mut engine = Engine::with_defaults("Cup").unwrap();
    let mut distance = 1.1;
    let mut outcome = Outcome::Start;
    let mut actions = Vec::new();
    for k in 0..6 {
        let d = engine
            .decide(&cup_ahead(&engine, k as f64 * 0.5, distance), outcome)
            .unwrap();
        actions.push(d.action.name().to_string());
        match d.action {
            Action::Stop(r) => {
                assert_eq!(r, geosem_engine::StopReason::Found, "{d}");
                assert!(
                    k >= 2,
                    "stopped on frame {k}, before 3 frames confirmed it: {actions:?}"
                );
                assert!(
                    d.why.because.contains("seen in 3 of the last 5 frames"),
                    "{d}"
                );
                return;
            }
            Action::Forward => distance -= 0.25,
            _ => {}
        }
        outcome = Outcome::Moved;
    }
    panic!("no stop: {actions:?}");
}
