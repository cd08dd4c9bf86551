//! `geosem detect IMAGE...`: runs the ONNX detector on image files, prints
//! each detection (model label, ontology class, confidence, box) and writes
//! an annotated PNG per image.

use anyhow::{bail, Context, Result};
use geosem_onnx::{annotate, ClassMap, DetectorConfig, OnnxDetector};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The repository root, as known at build time.
const REPO: &str = env!("CARGO_MANIFEST_DIR");
/// The class map compiled into the binary (used when models/classes/coco.yaml is not on disk).
const COCO_YAML: &str = include_str!("../../models/classes/coco.yaml");

#[derive(clap::Args)]
pub(crate) struct DetectArgs {
    /// Images to detect objects in (PNG or JPEG)
    #[arg(required = true)]
    images: Vec<PathBuf>,
    /// ONNX model (YOLOX or Ultralytics YOLOv8/YOLO11) [default: $GEOSEM_MODEL, else
    /// ../shared/models/yolox-nano/yolox_nano.onnx beside the repository]
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// Class names of the model, one per line [default: the model metadata, else a
    /// classes.txt / MODEL-STEM.classes.txt / *classes.txt beside the model]
    #[arg(long, value_name = "FILE")]
    classes: Option<PathBuf>,
    /// Model labels to ontology classes (YAML) [default: models/classes/coco.yaml]
    #[arg(long, value_name = "FILE")]
    class_map: Option<PathBuf>,
    /// Score threshold
    #[arg(long, default_value_t = DetectorConfig::default().score_threshold)]
    score: f32,
    /// NMS IoU threshold
    #[arg(long, default_value_t = DetectorConfig::default().iou_threshold)]
    iou: f32,
    /// ONNX Runtime intra-op threads (0: ONNX Runtime chooses)
    #[arg(long, default_value_t = DetectorConfig::default().threads)]
    threads: usize,
    /// Where the annotated PNGs go
    #[arg(long, value_name = "DIR", default_value = "out/detect")]
    out: PathBuf,
}

fn default_model() -> Option<PathBuf> {
    if let Some(m) = std::env::var_os("GEOSEM_MODEL").filter(|m| !m.is_empty()) {
        return Some(PathBuf::from(m));
    }
    let shared = std::env::var_os("GEOSEM_SHARED")
        .filter(|s| !s.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(REPO).join("../shared"));
    let model = shared.join("models/yolox-nano/yolox_nano.onnx");
    model.is_file().then_some(model)
}

fn class_map(arg: Option<&Path>) -> Result<ClassMap> {
    if let Some(path) = arg {
        return Ok(ClassMap::load(path)?);
    }
    let on_disk = Path::new(REPO).join("models/classes/coco.yaml");
    if on_disk.is_file() {
        return Ok(ClassMap::load(&on_disk)?);
    }
    Ok(ClassMap::parse(
        COCO_YAML,
        Path::new("models/classes/coco.yaml (built in)"),
    )?)
}

pub(crate) fn run(args: DetectArgs) -> Result<()> {
    let model = match args.model.clone().or_else(default_model) {
        Some(m) => m,
        None => bail!(
            "no model: pass --model FILE or set GEOSEM_MODEL (YOLOX-nano is in ../shared/models/yolox-nano/yolox_nano.onnx \
             when the shared data folder is beside the repository)"
        ),
    };
    let map = class_map(args.class_map.as_deref())?;
    let config = DetectorConfig {
        score_threshold: args.score,
        iou_threshold: args.iou,
        threads: args.threads,
        ..DetectorConfig::default()
    };
    let started = Instant::now();
    let mut detector =
        OnnxDetector::load_with_classes(&model, args.classes.as_deref(), &map, config)?;
    let info = detector.info();
    say!(
        "model {} ({}, {}x{} input, {} classes from {}), class map {}, loaded in {:.0} ms",
        model.display(),
        info.layout.name(),
        info.input_width,
        info.input_height,
        info.classes,
        info.class_names.source,
        map.source(),
        started.elapsed().as_secs_f64() * 1e3
    );
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create output directory {}", args.out.display()))?;

    let mut failed = 0;
    for path in &args.images {
        if let Err(e) = detect_one(&mut detector, path, &args.out) {
            failed += 1;
            eprintln!("error: {}: {e:#}", path.display());
        }
    }
    if detector.unmapped_dropped() > 0 {
        let per: Vec<String> = detector
            .unmapped_by_label()
            .iter()
            .map(|(l, n)| format!("{l}: {n}"))
            .collect();
        say!(
            "dropped {} detection(s) whose label has no ontology class in {} ({})",
            detector.unmapped_dropped(),
            map.source(),
            per.join(", ")
        );
    }
    if failed > 0 {
        bail!("{failed} of {} images failed", args.images.len());
    }
    Ok(())
}

fn detect_one(detector: &mut OnnxDetector, path: &Path, out: &Path) -> Result<()> {
    let mut image = geosem_onnx::load_image(path)?;
    let started = Instant::now();
    let found = detector.detect_labeled(&image)?;
    let ms = started.elapsed().as_secs_f64() * 1e3;
    say!(
        "{} ({}x{}): {} detection{} in {ms:.1} ms",
        path.display(),
        image.width(),
        image.height(),
        found.len(),
        if found.len() == 1 { "" } else { "s" }
    );
    for d in &found {
        let class = d
            .class
            .as_deref()
            .unwrap_or("(dropped: not in the class map)");
        say!(
            "  {:<14} -> {:<14} {:.3}  [{:.0}, {:.0}, {:.0}, {:.0}]",
            d.label,
            class,
            d.confidence,
            d.bbox.x0,
            d.bbox.y0,
            d.bbox.x1,
            d.bbox.y1
        );
    }
    annotate(&mut image, &found);
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "image".into());
    let target = out.join(format!("{stem}.detections.png"));
    image
        .save_with_format(&target, geosem_onnx::image::ImageFormat::Png)
        .with_context(|| format!("cannot write {}", target.display()))?;
    say!("  wrote {}", target.display());
    Ok(())
}
