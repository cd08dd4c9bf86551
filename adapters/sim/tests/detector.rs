//! The colour-key detector finds every visible object and nothing hidden.

mod common;
use common::*;
use geosem_engine::{Detector, RgbImage};
use geosem_sim::{ColourKeyDetector, ColourKeyOptions, PieceKind};

#[test]
fn colour_key_finds_every_visible_object_and_nothing_hidden() {
    let sim = sim_of(&[
        "{ id: chair, class: Chair, at: [2, 0], size: [0.6, 0.6], height: 1.0 }",
        "{ id: cup, class: Cup, at: [3, 0], size: [0.1, 0.1], height: 0.3 }",
        "{ id: table, class: Table, at: [4, 2], size: [1.2, 0.8], height: 0.75 }",
        "{ id: bottle, class: Bottle, at: [4, 2], size: [0.08, 0.08], height: 0.25, on: table }",
        "{ id: plant, class: HousePlant, at: [3, -2], size: [0.4, 0.4], height: 1.0 }",
        "{ id: fridge, class: Fridge, at: [-3, 0], size: [0.7, 0.7], height: 1.8 }",
    ]);
    let frame = sim.render_frame();
    let mut det = sim.detector(ColourKeyOptions::default());
    let found = det.detect(&frame.image).unwrap();
    let counts = frame.pixel_counts(sim.scene().pieces.len());
    for (piece, n) in sim.scene().pieces.iter().zip(&counts) {
        let PieceKind::Object(i) = piece.kind else {
            continue;
        };
        let o = &sim.world().objects[i];
        let hit = found.iter().find(|d| d.class == o.class);
        if *n >= 4 {
            let d = hit.unwrap_or_else(|| panic!("{} visible with {n} px but not detected", o.id));
            assert!(d.confidence > 0.3 && d.confidence <= 1.0);
        } else {
            assert!(hit.is_none(), "{} is hidden but detected", o.id);
        }
    }
    // The cup behind the chair and the fridge behind the robot are hidden.
    assert!(found
        .iter()
        .all(|d| d.class != "Cup" && d.class != "Fridge"));
    assert!(found.iter().any(|d| d.class == "Bottle"));
}

fn paint(img: &mut RgbImage, x0: u32, y0: u32, x1: u32, y1: u32, c: [u8; 3]) {
    for y in y0..y1 {
        for x in x0..x1 {
            img.put_pixel(x, y, image::Rgb(c));
        }
    }
}

#[test]
fn boxes_are_exact_and_confidence_falls_with_size_and_occlusion() {
    let mut img = RgbImage::from_pixel(320, 240, image::Rgb([0, 0, 0]));
    paint(&mut img, 10, 10, 90, 90, colour("Cup")); // large
    paint(&mut img, 150, 100, 160, 110, colour("Bottle")); // small
    paint(&mut img, 200, 100, 280, 180, colour("Mug")); // large, then notched
    paint(&mut img, 200, 100, 240, 140, colour("Chair"));
    let mut det = ColourKeyDetector::noise_free();
    let found = det.detect(&img).unwrap();
    let get = |c: &str| found.iter().find(|d| d.class == c).unwrap();
    let cup = get("Cup");
    assert_eq!(
        (cup.bbox.x0, cup.bbox.y0, cup.bbox.x1, cup.bbox.y1),
        (10.0, 10.0, 90.0, 90.0)
    );
    assert!(get("Bottle").confidence < cup.confidence);
    assert!(
        get("Mug").confidence < cup.confidence,
        "occluded mug scores lower"
    );
    assert_eq!(found.len(), 4);
}

#[test]
fn noise_options_drop_confuse_and_invent_deterministically() {
    let mut img = RgbImage::from_pixel(64, 48, image::Rgb([0, 0, 0]));
    paint(&mut img, 10, 10, 30, 30, colour("Cup"));
    let mut all_missed = ColourKeyDetector::new(
        geosem_sim::Palette::default(),
        ColourKeyOptions {
            miss_rate: 1.0,
            ..Default::default()
        },
    );
    assert!(all_missed.detect(&img).unwrap().is_empty());
    let mut confused = ColourKeyDetector::new(
        geosem_sim::Palette::default(),
        ColourKeyOptions {
            confusion_rate: 1.0,
            ..Default::default()
        },
    );
    let d = confused.detect(&img).unwrap();
    assert_eq!(d.len(), 1);
    assert_ne!(d[0].class, "Cup");
    let opts = ColourKeyOptions {
        false_positive_rate: 1.0,
        seed: 7,
        ..Default::default()
    };
    let a = ColourKeyDetector::new(geosem_sim::Palette::default(), opts.clone())
        .detect(&img)
        .unwrap();
    let b = ColourKeyDetector::new(geosem_sim::Palette::default(), opts)
        .detect(&img)
        .unwrap();
    assert_eq!(a.len(), 2);
    assert_eq!(a, b, "same seed, same noise");
}

#[test]
fn tiny_images_are_an_error_not_a_panic() {
    let mut det = ColourKeyDetector::noise_free();
    assert!(det.detect(&RgbImage::new(1, 1)).is_err());
    assert!(det.detect(&RgbImage::new(0, 0)).is_err());
}

/// Runs of missed frames of one object seen `frames` times in a row.
fn miss_runs(options: ColourKeyOptions, frames: usize) -> Vec<usize> {
    let mut img = RgbImage::from_pixel(64, 48, image::Rgb([0, 0, 0]));
    paint(&mut img, 10, 10, 30, 30, colour("Cup"));
    let mut d = ColourKeyDetector::new(geosem_sim::Palette::default(), options);
    let mut runs = Vec::new();
    let mut run = 0;
    for _ in 0..frames {
        if d.detect(&img).unwrap().is_empty() {
            run += 1;
        } else if run > 0 {
            runs.push(run);
            run = 0;
        }
    }
    runs
}

#[test]
fn a_miss_lasts_a_drawn_number_of_frames_and_keeps_the_missed_fraction() {
    let frames = 20_000;
    let persistent = miss_runs(
        ColourKeyOptions {
            miss_rate: 0.2,
            miss_frames: 6.0,
            seed: 3,
            ..Default::default()
        },
        frames,
    );
    let missed: usize = persistent.iter().sum();
    let fraction = missed as f64 / frames as f64;
    let mean_run = missed as f64 / persistent.len() as f64;
    assert!((fraction - 0.2).abs() < 0.03, "missed fraction {fraction}");
    // Back-to-back misses merge into one run, so a run is a little longer
    // than one drawn miss.
    assert!((5.0..8.5).contains(&mean_run), "mean run {mean_run}");
    // Drawn per frame (mean length 1): the same fraction in short runs.
    let per_frame = miss_runs(
        ColourKeyOptions {
            miss_rate: 0.2,
            miss_frames: 1.0,
            seed: 3,
            ..Default::default()
        },
        frames,
    );
    let missed: usize = per_frame.iter().sum();
    let mean_run = missed as f64 / per_frame.len() as f64;
    assert!((missed as f64 / frames as f64 - 0.2).abs() < 0.03);
    assert!(mean_run < 1.5, "mean run {mean_run}");
}
