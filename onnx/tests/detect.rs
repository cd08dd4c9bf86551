//! The ONNX detector end to end through ONNX Runtime: exact boxes on the tiny
//! committed models (tests/fixtures, see the README there), YOLOX-nano on the
//! shared sample photos when ../shared is present, and the error paths.
//!
//! These tests need libonnxruntime (run `scripts/fetch-onnxruntime`, or set
//! ORT_DYLIB_PATH); without it they fail with a message saying so.

use geosem_engine::{DetectError, Detector, DetectorChain};
use geosem_onnx::{
    BBox, ClassMap, DetectorConfig, LabeledDetection, LayoutKind, OnnxDetector, OnnxError, RgbImage,
};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn load(model: &Path, config: DetectorConfig) -> OnnxDetector {
    OnnxDetector::load(model, &ClassMap::coco(), config).unwrap_or_else(|e| panic!("{e}"))
}

/// The shared data folder: $GEOSEM_SHARED, else ../shared beside the repository.
fn shared() -> Option<PathBuf> {
    let dir = std::env::var_os("GEOSEM_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared"));
    if dir.join("models/yolox-nano/yolox_nano.onnx").is_file() {
        Some(dir)
    } else {
        eprintln!(
            "note: {} has no models/yolox-nano; skipping the YOLOX-nano checks (set GEOSEM_SHARED)",
            dir.display()
        );
        None
    }
}

fn assert_box(d: &LabeledDetection, label: &str, class: Option<&str>, score: f32, b: [f32; 4]) {
    assert_eq!(d.label, label, "{d:?}");
    assert_eq!(d.class.as_deref(), class, "{d:?}");
    assert!(
        (d.confidence - score).abs() < 1e-4,
        "{d:?}: want score {score}"
    );
    let got = [d.bbox.x0, d.bbox.y0, d.bbox.x1, d.bbox.y1];
    for (g, w) in got.iter().zip(b) {
        assert!((g - w).abs() < 1e-3, "{d:?}: want box {b:?}");
    }
}

fn grey(w: u32, h: u32) -> RgbImage {
    RgbImage::from_pixel(w, h, image::Rgb([90, 120, 150]))
}

#[test]
fn yolox_tiny_decodes_thresholds_and_suppresses_exactly() {
    let mut det = load(&fixture("yolox_tiny.onnx"), DetectorConfig::default());
    let info = det.info();
    assert_eq!(info.layout, LayoutKind::Yolox);
    assert_eq!(
        (
            info.input_width,
            info.input_height,
            info.classes,
            info.anchors
        ),
        (64, 64, 3, 84)
    );
    assert!(info.class_names.source.ends_with("yolox_tiny.classes.txt"));
    // 128x96 -> scale 0.5 into 64x64, padded bottom: boxes double, clipped at y = 96.
    let found = det.detect_labeled(&grey(128, 96)).unwrap();
    assert_eq!(found.len(), 4, "{found:#?}");
    assert_box(
        &found[0],
        "cup",
        Some("Cup"),
        0.81,
        [20.0, 20.0, 60.0, 60.0],
    );
    assert_box(&found[1], "kite", None, 0.8, [4.0, 80.0, 44.0, 96.0]);
    assert_box(
        &found[2],
        "diningtable",
        Some("DiningTable"),
        0.7,
        [22.0, 22.0, 62.0, 62.0],
    );
    assert_box(
        &found[3],
        "cup",
        Some("Cup"),
        0.5,
        [80.0, 80.0, 120.0, 96.0],
    );
    assert_eq!(det.unmapped_dropped(), 1);

    let ontology = det.detect(&grey(128, 96)).unwrap();
    let classes: Vec<&str> = ontology.iter().map(|d| d.class.as_str()).collect();
    assert_eq!(classes, ["Cup", "DiningTable", "Cup"]);
    assert_eq!(
        ontology[0].bbox,
        BBox::new(20.0, 20.0, 60.0, 60.0).clamp_like(&ontology[0].bbox)
    );
    assert_eq!(det.unmapped_dropped(), 2);
    assert_eq!(det.unmapped_by_label().get("kite"), Some(&2));
    assert_eq!(det.frames(), 2);
    assert_eq!(det.name(), "yolox_tiny");
}

trait ClampLike {
    fn clamp_like(self, other: &BBox) -> BBox;
}
impl ClampLike for BBox {
    /// `self` when every coordinate is within 1e-3 of `other`, else `self` unchanged (so the equality fails).
    fn clamp_like(self, other: &BBox) -> BBox {
        let close = [
            (self.x0, other.x0),
            (self.y0, other.y0),
            (self.x1, other.x1),
            (self.y1, other.y1),
        ]
        .iter()
        .all(|(a, b)| (a - b).abs() < 1e-3);
        if close {
            *other
        } else {
            self
        }
    }
}

#[test]
fn yolox_thresholds_are_configurable() {
    let config = DetectorConfig {
        score_threshold: 0.15,
        iou_threshold: 0.9,
        ..DetectorConfig::default()
    };
    let mut det = load(&fixture("yolox_tiny.onnx"), config);
    let found = det.detect_labeled(&grey(64, 64)).unwrap();
    let scores: Vec<f32> = found
        .iter()
        .map(|d| (d.confidence * 100.0).round() / 100.0)
        .collect();
    // IoU 0.9 keeps the 0.60 cup; threshold 0.15 lets the 0.20 cup in.
    assert_eq!(scores, [0.81, 0.8, 0.7, 0.6, 0.5, 0.2]);

    let config = DetectorConfig {
        class_agnostic_nms: true,
        max_detections: 2,
        ..DetectorConfig::default()
    };
    let mut det = load(&fixture("yolox_tiny.onnx"), config);
    let found = det.detect_labeled(&grey(64, 64)).unwrap();
    let labels: Vec<&str> = found.iter().map(|d| d.label.as_str()).collect();
    assert_eq!(labels, ["cup", "kite"]);
}

#[test]
fn yolov8_tiny_reads_metadata_names_and_centred_letterbox() {
    let mut det = load(&fixture("yolov8_tiny.onnx"), DetectorConfig::default());
    let info = det.info();
    assert_eq!(info.layout, LayoutKind::Ultralytics);
    assert_eq!((info.classes, info.anchors), (3, 8));
    assert_eq!(info.class_names.names, ["cup", "dining table", "kite"]);
    // 128x96 -> 64x48 with 8 px of padding on top.
    let found = det.detect_labeled(&grey(128, 96)).unwrap();
    assert_eq!(found.len(), 4, "{found:#?}");
    assert_box(&found[0], "kite", None, 0.9, [10.0, 54.0, 30.0, 74.0]);
    assert_box(
        &found[1],
        "cup",
        Some("Cup"),
        0.85,
        [20.0, 20.0, 60.0, 60.0],
    );
    assert_box(
        &found[2],
        "dining table",
        Some("DiningTable"),
        0.7,
        [22.0, 22.0, 62.0, 62.0],
    );
    assert_box(
        &found[3],
        "cup",
        Some("Cup"),
        0.5,
        [80.0, 44.0, 120.0, 84.0],
    );
    assert_eq!(det.unmapped_dropped(), 1);
}

#[test]
fn onnx_detectors_chain_with_a_fallback() {
    // The primary finds nothing at threshold 0.95; the fallback runs.
    let strict = DetectorConfig {
        score_threshold: 0.95,
        ..DetectorConfig::default()
    };
    let primary = load(&fixture("yolox_tiny.onnx"), strict);
    let fallback = load(&fixture("yolov8_tiny.onnx"), DetectorConfig::default());
    let mut chain = DetectorChain::new(Box::new(primary), Some(Box::new(fallback)));
    assert_eq!(chain.name(), "yolox_tiny -> yolov8_tiny");
    let found = chain.detect(&grey(128, 96)).unwrap();
    assert_eq!(found.len(), 3);
    assert_eq!(chain.fallback_runs, 1);
}

#[test]
fn explicit_classes_file_must_match_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let names = dir.path().join("two.txt");
    std::fs::write(&names, "cup\nbowl\n").unwrap();
    let e = OnnxDetector::load_with_classes(
        fixture("yolox_tiny.onnx"),
        Some(&names),
        &ClassMap::coco(),
        DetectorConfig::default(),
    )
    .err()
    .expect("two names for three classes");
    assert!(
        matches!(
            e,
            OnnxError::ClassCountMismatch {
                model_classes: 3,
                names: 2,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("two.txt"), "{e}");

    // Labels from an explicit file win over the ones beside the model.
    std::fs::write(&names, "bowl\nchair\nbed\n").unwrap();
    let mut det = OnnxDetector::load_with_classes(
        fixture("yolox_tiny.onnx"),
        Some(&names),
        &ClassMap::coco(),
        DetectorConfig::default(),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let found = det.detect(&grey(64, 64)).unwrap();
    assert_eq!(found[0].class, "Bowl");
}

#[test]
fn unexpected_output_shape_is_a_typed_error_naming_file_and_shape() {
    let model = fixture("bad_shape.onnx");
    let e = OnnxDetector::load(&model, &ClassMap::coco(), DetectorConfig::default())
        .err()
        .expect("bad shape");
    let OnnxError::UnsupportedModel { path, .. } = &e else {
        panic!("{e}")
    };
    assert_eq!(path, &model);
    let text = e.to_string();
    assert!(
        text.contains("bad_shape.onnx") && text.contains("[1, 2, 3, 4]"),
        "{text}"
    );
    eprintln!("{text}");
}

#[test]
fn truncated_model_is_a_load_error() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(fixture("yolox_tiny.onnx")).unwrap();
    let model = dir.path().join("truncated.onnx");
    std::fs::write(&model, &bytes[..bytes.len() / 2]).unwrap();
    let e = OnnxDetector::load(&model, &ClassMap::coco(), DetectorConfig::default())
        .err()
        .expect("truncated");
    assert!(matches!(e, OnnxError::ModelLoad { .. }), "{e}");
    assert!(e.to_string().contains("truncated.onnx"), "{e}");
    // ONNX Runtime's error is kept as the cause, not only as text.
    assert!(std::error::Error::source(&e).is_some(), "{e}");
}

#[test]
fn missing_model_and_bad_config_are_typed_errors() {
    let e = OnnxDetector::load(
        "/nonexistent/model.onnx",
        &ClassMap::coco(),
        DetectorConfig::default(),
    )
    .err()
    .expect("missing");
    assert!(matches!(e, OnnxError::ModelMissing { .. }), "{e}");
    assert_eq!(
        e.to_string(),
        "model file /nonexistent/model.onnx not found"
    );
    let config = DetectorConfig {
        iou_threshold: 1.5,
        ..DetectorConfig::default()
    };
    let e = OnnxDetector::load(fixture("yolox_tiny.onnx"), &ClassMap::coco(), config)
        .err()
        .expect("config");
    assert!(matches!(e, OnnxError::Config(_)), "{e}");
}

#[test]
fn malformed_class_map_file_is_located() {
    let dir = tempfile::tempdir().unwrap();
    let map = dir.path().join("map.yaml");
    std::fs::write(&map, "cup: Cup\nbowl: [Bowl\n").unwrap();
    let e = ClassMap::load(&map).unwrap_err();
    let text = e.to_string();
    assert!(text.starts_with(&format!("{}:", map.display())), "{text}");
    assert!(matches!(e, OnnxError::ClassMap { line: 2.., .. }), "{text}");
    std::fs::write(&map, "cup: Cup\nwine glass: Wine Glass\n").unwrap();
    let e = ClassMap::load(&map).unwrap_err();
    assert!(
        e.to_string().starts_with(&format!("{}:2:", map.display())),
        "{e}"
    );
    let e = ClassMap::load(&dir.path().join("absent.yaml")).unwrap_err();
    assert!(matches!(e, OnnxError::Io { .. }), "{e}");
}

#[test]
fn corrupt_and_empty_images_are_clear_errors() {
    let png = std::fs::read(fixture("yolox_tiny.onnx")).unwrap();
    let e = geosem_onnx::decode_image(&png, Path::new("frame.png")).unwrap_err();
    assert!(matches!(e, OnnxError::Image { .. }), "{e}");
    assert!(
        std::error::Error::source(&e).is_some(),
        "the decoder's error is kept"
    );
    assert!(
        e.to_string().starts_with("cannot decode image frame.png"),
        "{e}"
    );
    // A PNG cut in half.
    let mut bytes = Vec::new();
    grey(32, 32)
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .unwrap();
    let e =
        geosem_onnx::decode_image(&bytes[..bytes.len() / 2], Path::new("half.png")).unwrap_err();
    assert!(matches!(e, OnnxError::Image { .. }), "{e}");
    let e = geosem_onnx::load_image(Path::new("/nonexistent/frame.png")).unwrap_err();
    assert!(matches!(e, OnnxError::Io { .. }), "{e}");

    let mut det = load(&fixture("yolox_tiny.onnx"), DetectorConfig::default());
    let e = det.detect(&RgbImage::new(0, 0)).unwrap_err();
    assert!(
        matches!(
            e,
            DetectError::ImageTooSmall {
                width: 0,
                height: 0,
                ..
            }
        ),
        "{e}"
    );
    // Odd sizes work: 1x1, very wide, very tall.
    for (w, h) in [(1, 1), (1000, 3), (3, 700)] {
        det.detect(&grey(w, h))
            .unwrap_or_else(|e| panic!("{w}x{h}: {e}"));
    }
}

#[test]
fn yolox_nano_finds_the_cup_and_table_on_coffee() {
    let Some(shared) = shared() else { return };
    let mut det = load(
        &shared.join("models/yolox-nano/yolox_nano.onnx"),
        DetectorConfig::default(),
    );
    assert_eq!(det.info().layout, LayoutKind::Yolox);
    assert_eq!((det.info().input_width, det.info().classes), (416, 80));
    let image = geosem_onnx::load_image(&shared.join("images/coffee.png")).unwrap();
    let found = det.detect_labeled(&image).unwrap();
    eprintln!("coffee.png: {found:#?}");
    let cup = found
        .iter()
        .find(|d| d.class.as_deref() == Some("Cup"))
        .expect("a cup");
    assert!(cup.confidence > 0.8, "{cup:?}");
    let want = [162.0, 15.0, 422.0, 293.0];
    let got = [cup.bbox.x0, cup.bbox.y0, cup.bbox.x1, cup.bbox.y1];
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() < 6.0, "cup box {got:?}, reference {want:?}");
    }
    assert!(
        found
            .iter()
            .any(|d| d.class.as_deref() == Some("DiningTable")),
        "{found:#?}"
    );
}

#[test]
fn yolox_nano_finds_nothing_confident_on_rocket() {
    let Some(shared) = shared() else { return };
    let mut det = load(
        &shared.join("models/yolox-nano/yolox_nano.onnx"),
        DetectorConfig::default(),
    );
    let image = geosem_onnx::load_image(&shared.join("images/rocket.png")).unwrap();
    let found = det.detect_labeled(&image).unwrap();
    eprintln!("rocket.png: {found:#?}");
    assert!(found.iter().all(|d| d.confidence <= 0.5), "{found:#?}");
}

#[test]
fn yolox_nano_finds_the_astronaut() {
    let Some(shared) = shared() else { return };
    let mut det = load(
        &shared.join("models/yolox-nano/yolox_nano.onnx"),
        DetectorConfig::default(),
    );
    let image = geosem_onnx::load_image(&shared.join("images/astronaut.png")).unwrap();
    let found = det.detect(&image).unwrap();
    let person = found
        .iter()
        .find(|d| d.class == "Person")
        .expect("a person");
    assert!(person.confidence > 0.85, "{person:?}");
}

#[test]
fn dynamic_dimensions_use_imgsz_and_a_probe_run() {
    let mut det = load(&fixture("yolov8_dynamic.onnx"), DetectorConfig::default());
    let info = det.info();
    assert_eq!(info.layout, LayoutKind::Ultralytics);
    assert_eq!(
        (
            info.input_width,
            info.input_height,
            info.classes,
            info.anchors
        ),
        (64, 64, 3, 8)
    );
    let found = det.detect(&grey(128, 96)).unwrap();
    assert_eq!(found.len(), 3);
    assert_eq!(found[0].class, "Cup");
    assert!((found[0].confidence - 0.85).abs() < 1e-4);
}

#[test]
fn the_detector_is_send() {
    fn send<T: Send>() {}
    send::<OnnxDetector>();
    let _: Box<dyn Detector> =
        Box::new(load(&fixture("yolox_tiny.onnx"), DetectorConfig::default()));
}

#[test]
fn config_has_serde_defaults() {
    let config: DetectorConfig =
        serde_saphyr::from_str("score_threshold: 0.5\nlayout: yolox\n").unwrap();
    assert_eq!(config.score_threshold, 0.5);
    assert_eq!(config.layout, Some(LayoutKind::Yolox));
    assert_eq!(
        config.iou_threshold,
        DetectorConfig::default().iou_threshold
    );
    assert!(serde_saphyr::from_str::<DetectorConfig>("score: 0.5\n").is_err());
}
