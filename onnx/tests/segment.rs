//! The segmentation free-space estimator end to end through ONNX Runtime,
//! on the tiny hand-weighted models of tests/fixtures (make_tiny_segmenter.py:
//! a pixel is ADE20K floor, label 3, exactly when it is warm, r > b): the
//! boundary row per column, the distance geosem-freespace gives that row,
//! and the error paths.
//!
//! These tests need libonnxruntime (run `scripts/fetch-onnxruntime`, or set
//! ORT_DYLIB_PATH); without it they fail with a message saying so.

use geosem_engine::{FreeSpaceEstimator, SceneLayout};
use geosem_freespace::CameraGeometry;
use geosem_onnx::{
    OnnxError, OnnxFreeSpace, RgbImage, SegmentationConfig, SegmentationModel, SegmentationOutput,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn camera() -> CameraGeometry {
    CameraGeometry::new(0.8, -20.0, 70.0).unwrap()
}

fn load(name: &str, config: SegmentationConfig) -> OnnxFreeSpace {
    OnnxFreeSpace::load(fixture(name), config, camera()).unwrap_or_else(|e| panic!("{e}"))
}

const FLOOR: [u8; 3] = [150, 100, 60]; // warm: ADE20K floor
const WALL: [u8; 3] = [120, 125, 140]; // cool: wall
const RUG: [u8; 3] = [40, 160, 50]; // green: rug

/// Floor from row `boundary(u)` down, wall above.
fn room(w: u32, h: u32, boundary: impl Fn(u32) -> u32) -> RgbImage {
    RgbImage::from_fn(w, h, |u, v| {
        image::Rgb(if v >= boundary(u) { FLOOR } else { WALL })
    })
}

#[test]
fn logits_at_a_quarter_of_the_input_give_the_boundary_row_per_column() {
    let est = load("seg_logits_tiny.onnx", SegmentationConfig::default());
    let info = est.model().info();
    assert_eq!(
        info.output,
        SegmentationOutput::Logits { classes: 150 },
        "{info:?}"
    );
    assert_eq!((info.input_width, info.input_height), (64, 64));
    // A 64x64 frame: the 16x16 label map has 4-pixel cells, so a boundary
    // on a multiple of 4 is exact. Left half floor from row 40, right from 24.
    let boundary = |u: u32| if u < 32 { 40 } else { 24 };
    let img = room(64, 64, boundary);
    let rows = est.floor_rows(&img).unwrap();
    let want: Vec<u32> = (0..64).map(boundary).collect();
    assert_eq!(rows, want);
    // The distances are geosem-freespace's for those rows.
    let cols = est.try_columns(&img).unwrap();
    assert_eq!(cols, camera().distances_of_rows(&want, 64, 64).unwrap());
    assert!(cols[0] < cols[63], "the left wall is nearer: {cols:?}");
}

#[test]
fn a_label_map_model_on_a_larger_frame_scales_rows_and_columns() {
    let est = load("seg_labels_tiny.onnx", SegmentationConfig::default());
    assert_eq!(est.model().info().output, SegmentationOutput::Labels);
    // 128x96 into 64x64: columns halve, rows shrink by 1.5; a boundary on a
    // multiple of 3 rows lands on a label row edge.
    let boundary = |u: u32| 45 + 3 * (u / 16); // rows 45..66, a slanted wall foot
    let img = room(128, 96, boundary);
    let rows = est.floor_rows(&img).unwrap();
    for (u, &r) in rows.iter().enumerate() {
        let want = boundary(u as u32);
        assert!(
            r.abs_diff(want) <= 2,
            "column {u}: row {r}, want {want} (all: {rows:?})"
        );
    }
    let cols = est.try_columns(&img).unwrap();
    let truth = camera()
        .distances_of_rows(&(0..128).map(boundary).collect::<Vec<_>>(), 128, 96)
        .unwrap();
    for (u, (a, b)) in cols.iter().zip(&truth).enumerate() {
        assert!((a - b).abs() <= 0.1 * b, "column {u}: {a} m, want {b} m");
    }
}

#[test]
fn which_labels_are_floor_is_configuration() {
    // A green rug in front, the floor behind it, a wall at the top.
    let img = RgbImage::from_fn(64, 64, |_, v| {
        image::Rgb(match v {
            0..16 => WALL,
            16..40 => FLOOR,
            _ => RUG,
        })
    });
    let ade = load("seg_labels_tiny.onnx", SegmentationConfig::default());
    assert!(ade.floor_rows(&img).unwrap().iter().all(|&r| r == 16));
    let floor_only = load(
        "seg_labels_tiny.onnx",
        SegmentationConfig {
            floor_labels: vec![3],
            ..Default::default()
        },
    );
    assert!(
        floor_only
            .floor_rows(&img)
            .unwrap()
            .iter()
            .all(|&r| r == 64),
        "a rug that is not floor is an obstacle right in front"
    );
}

#[test]
fn the_channel_order_matters() {
    // Read as BGR, the warm floor is cool: wall everywhere, no floor.
    let est = load(
        "seg_logits_tiny.onnx",
        SegmentationConfig {
            bgr: true,
            ..Default::default()
        },
    );
    let img = room(64, 64, |_| 32);
    assert!(est.floor_rows(&img).unwrap().iter().all(|&r| r == 64));
    assert!(est.try_columns(&img).unwrap().iter().all(|&d| d == 0.0));
}

#[test]
fn a_dynamic_input_takes_the_configured_size_and_floor_to_the_top_is_open() {
    let est = load(
        "seg_dynamic.onnx",
        SegmentationConfig {
            input_size: Some([48, 32]),
            ..Default::default()
        },
    );
    let info = est.model().info();
    assert_eq!((info.input_width, info.input_height), (48, 32));
    let img = RgbImage::from_pixel(96, 64, image::Rgb(FLOOR));
    assert!(est.floor_rows(&img).unwrap().iter().all(|&r| r == 0));
    assert!(est
        .try_columns(&img)
        .unwrap()
        .iter()
        .all(|d| d.is_infinite()));
    let layout = SceneLayout::default();
    let fs = est.estimate(&img, &layout);
    assert_eq!(fs.per_area.len(), layout.areas.len());
    assert!(fs.per_area.iter().all(|d| d.is_infinite()));
}

#[test]
fn one_model_serves_estimators_of_two_cameras() {
    let model = Arc::new(
        SegmentationModel::load(
            fixture("seg_logits_tiny.onnx"),
            SegmentationConfig::default(),
        )
        .unwrap(),
    );
    let low = OnnxFreeSpace::new(Arc::clone(&model), camera());
    let high = OnnxFreeSpace::new(model, CameraGeometry::new(1.6, -20.0, 70.0).unwrap());
    let img = room(64, 64, |_| 40);
    let (a, b) = (low.columns(&img), high.columns(&img));
    assert_eq!(a.len(), 64);
    assert!(
        (b[32] / a[32] - 2.0).abs() < 1e-3,
        "twice the height, twice the distance: {} vs {}",
        a[32],
        b[32]
    );
}

#[test]
fn an_empty_image_is_an_error_and_nothing_known_through_the_trait() {
    let est = load("seg_logits_tiny.onnx", SegmentationConfig::default());
    let empty = RgbImage::new(0, 0);
    assert!(matches!(
        est.try_columns(&empty),
        Err(OnnxError::BadFrame { .. })
    ));
    assert!(est.columns(&empty).is_empty());
    let layout = SceneLayout::default();
    let fs = est.estimate(&empty, &layout);
    assert_eq!(fs.per_area.len(), layout.areas.len());
    assert!(fs.per_area.iter().all(|d| d.is_infinite()));
    // A one-pixel frame is read, not refused.
    assert_eq!(est.columns(&RgbImage::new(1, 1)).len(), 1);
}

#[test]
fn an_empty_label_map_is_an_error_not_a_panic() {
    let est = load(
        "seg_empty.onnx",
        SegmentationConfig {
            input_size: Some([64, 64]),
            ..Default::default()
        },
    );
    let img = room(64, 64, |_| 32);
    let e = est.try_columns(&img).unwrap_err();
    assert!(matches!(e, OnnxError::LabelMap { .. }), "{e}");
    assert!(e.to_string().contains("seg_empty.onnx"), "{e}");
    assert!(est.columns(&img).is_empty());
    let fs = est.estimate(&img, &SceneLayout::default());
    assert!(fs.per_area.iter().all(|d| d.is_infinite()));
}

#[test]
fn a_model_without_a_label_map_is_refused_at_load() {
    for name in ["seg_no_map.onnx", "yolov8_tiny.onnx"] {
        let e = SegmentationModel::load(fixture(name), SegmentationConfig::default()).unwrap_err();
        let text = e.to_string();
        assert!(
            matches!(e, OnnxError::UnsupportedSegmenter { .. }),
            "{name}: {text}"
        );
        assert!(
            text.contains(name) && text.contains("[1, classes, h, w]"),
            "{text}"
        );
    }
}

#[test]
fn a_floor_label_the_model_does_not_score_is_refused_at_load() {
    let e = SegmentationModel::load(
        fixture("seg_logits_tiny.onnx"),
        SegmentationConfig {
            floor_labels: vec![3, 150],
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(
        matches!(&e, OnnxError::SegmentationConfig(m) if m.contains("150")),
        "{e}"
    );
}

#[test]
fn bad_settings_and_missing_files_are_typed_errors() {
    for config in [
        SegmentationConfig {
            floor_labels: vec![],
            ..Default::default()
        },
        SegmentationConfig {
            std: [0.2, 0.0, 0.2],
            ..Default::default()
        },
        SegmentationConfig {
            min_run: 0,
            ..Default::default()
        },
        SegmentationConfig {
            input_size: Some([0, 64]),
            ..Default::default()
        },
    ] {
        assert!(
            matches!(
                SegmentationModel::load(fixture("seg_logits_tiny.onnx"), config.clone()),
                Err(OnnxError::SegmentationConfig(_))
            ),
            "{config:?}"
        );
    }
    assert!(matches!(
        SegmentationModel::load(fixture("no_such.onnx"), SegmentationConfig::default()),
        Err(OnnxError::ModelMissing { .. })
    ));
}
