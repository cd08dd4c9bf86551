//! Per-frame latency of the ONNX detector at 640x480 on one core
//! (`threads = 1`): decode a PNG and a JPEG, letterbox, infer, postprocess,
//! and the whole pipeline. Uses YOLOX-nano from the shared data folder
//! ($GEOSEM_SHARED, else ../shared beside the repository) and coffee.png
//! scaled to 640x480; without them it measures the tiny test model.
//!
//! `cargo bench -p geosem-onnx --bench detect` prints criterion's estimates,
//! then p50/p99 per stage from a plain loop of 300 frames.

use criterion::Criterion;
use geosem_onnx::image::{self, imageops::FilterType, ImageFormat};
use geosem_onnx::{ClassMap, DetectorConfig, OnnxDetector, RgbImage};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

struct Setup {
    detector: OnnxDetector,
    png: Vec<u8>,
    jpeg: Vec<u8>,
    frame: RgbImage,
}

fn setup() -> Setup {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    let shared = std::env::var_os("GEOSEM_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| here.join("../../shared"));
    let nano = shared.join("models/yolox-nano/yolox_nano.onnx");
    let (model, source) = if nano.is_file() {
        let photo = geosem_onnx::load_image(&shared.join("images/coffee.png"))
            .unwrap_or_else(|e| panic!("{e}"));
        (
            nano,
            image::imageops::resize(&photo, 640, 480, FilterType::Triangle),
        )
    } else {
        eprintln!(
            "note: {} not found; measuring the tiny test model on a synthetic frame",
            nano.display()
        );
        let frame = RgbImage::from_fn(640, 480, |x, y| {
            image::Rgb([(x % 256) as u8, (y % 256) as u8, ((x * y) % 251) as u8])
        });
        (here.join("tests/fixtures/yolox_tiny.onnx"), frame)
    };
    let config = DetectorConfig {
        threads: 1,
        ..DetectorConfig::default()
    };
    let detector =
        OnnxDetector::load(&model, &ClassMap::coco(), config).unwrap_or_else(|e| panic!("{e}"));
    let encode = |format| {
        let mut bytes = Vec::new();
        source
            .write_to(&mut std::io::Cursor::new(&mut bytes), format)
            .unwrap_or_else(|e| panic!("{e}"));
        bytes
    };
    let (png, jpeg) = (encode(ImageFormat::Png), encode(ImageFormat::Jpeg));
    eprintln!(
        "model {} ({}x{} input), frame 640x480, PNG {} bytes, JPEG {} bytes",
        model.display(),
        detector.info().input_width,
        detector.info().input_height,
        png.len(),
        jpeg.len()
    );
    Setup {
        detector,
        png,
        jpeg,
        frame: source,
    }
}

fn decode(bytes: &[u8]) -> RgbImage {
    geosem_onnx::decode_image(bytes, Path::new("frame")).unwrap_or_else(|e| panic!("{e}"))
}

fn criterion_benches(c: &mut Criterion, s: &mut Setup) {
    let mut g = c.benchmark_group("detect_640x480_1thread");
    g.bench_function("decode_png", |b| b.iter(|| decode(black_box(&s.png))));
    g.bench_function("decode_jpeg", |b| b.iter(|| decode(black_box(&s.jpeg))));
    let det = &mut s.detector;
    let frame = &s.frame;
    g.bench_function("preprocess", |b| {
        b.iter(|| {
            det.preprocess(black_box(frame))
                .unwrap_or_else(|e| panic!("{e}"))
        })
    });
    let lb = det.preprocess(frame).unwrap_or_else(|e| panic!("{e}"));
    g.bench_function("infer", |b| {
        b.iter(|| det.infer().unwrap_or_else(|e| panic!("{e}")))
    });
    g.bench_function("postprocess", |b| {
        b.iter(|| det.postprocess(black_box(&lb)))
    });
    let (png, jpeg) = (&s.png, &s.jpeg);
    g.bench_function("pipeline_jpeg", |b| {
        b.iter(|| {
            det.detect_labeled(&decode(black_box(jpeg)))
                .unwrap_or_else(|e| panic!("{e}"))
        })
    });
    g.bench_function("pipeline_png", |b| {
        b.iter(|| {
            det.detect_labeled(&decode(black_box(png)))
                .unwrap_or_else(|e| panic!("{e}"))
        })
    });
    g.finish();
}

fn percentile(v: &mut [Duration], p: f64) -> f64 {
    v.sort();
    let i = ((v.len() as f64 - 1.0) * p).round() as usize;
    v[i].as_secs_f64() * 1e3
}

/// p50/p99 per stage over `frames` frames of the JPEG and PNG pipelines.
fn percentiles(s: &mut Setup, frames: usize) {
    let stages = ["decode", "preprocess", "infer", "postprocess", "total"];
    for (name, bytes) in [("jpeg", s.jpeg.clone()), ("png", s.png.clone())] {
        let mut t: Vec<Vec<Duration>> = vec![Vec::with_capacity(frames); stages.len()];
        for _ in 0..frames {
            let t0 = Instant::now();
            let frame = decode(&bytes);
            let t1 = Instant::now();
            let lb = s
                .detector
                .preprocess(&frame)
                .unwrap_or_else(|e| panic!("{e}"));
            let t2 = Instant::now();
            s.detector.infer().unwrap_or_else(|e| panic!("{e}"));
            let t3 = Instant::now();
            black_box(s.detector.postprocess(&lb));
            let t4 = Instant::now();
            for (i, d) in [t1 - t0, t2 - t1, t3 - t2, t4 - t3, t4 - t0]
                .into_iter()
                .enumerate()
            {
                t[i].push(d);
            }
        }
        println!("pipeline {name}, 640x480, threads=1, {frames} frames (ms):");
        println!("  {:<12} {:>8} {:>8}", "stage", "p50", "p99");
        for (i, stage) in stages.iter().enumerate() {
            println!(
                "  {:<12} {:>8.2} {:>8.2}",
                stage,
                percentile(&mut t[i], 0.5),
                percentile(&mut t[i], 0.99)
            );
        }
    }
}

fn main() {
    let mut setup = setup();
    let bench_mode = std::env::args().any(|a| a == "--bench");
    let mut c = Criterion::default().configure_from_args();
    criterion_benches(&mut c, &mut setup);
    c.final_summary();
    // Under `cargo test` (no --bench) just check the loop runs.
    percentiles(&mut setup, if bench_mode { 300 } else { 3 });
}
