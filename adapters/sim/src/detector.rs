//! The colour-key detector: the simulator's stand-in for a learned detector.
//!
//! It labels every pixel whose colour is a class colour of the palette,
//! groups equal labels into 4-connected regions and reports one detection
//! per region: the class, the region's bounding box and a confidence built
//! from image cues only (never the simulator's ground truth):
//!
//! - size: `sqrt(pixels) / image height` (a far object is small), saturating
//!   at [`ColourKeyOptions::full_size`];
//! - occlusion: the fraction of the box the region fills (a partly hidden
//!   object leaves holes or a ragged outline) and whether it is cut by the
//!   image border. Door and opening frames are hollow by design and skip the
//!   fill cue.
//!
//! Anything fully hidden has no pixels and is not detected. Two instances of
//! a class that touch in the image merge into one detection, like a real
//! detector's NMS would often do. For robustness runs a seeded RNG can drop
//! detections (misses that last a drawn number of frames), swap classes
//! (confusion) and add false positives: [`crate::noise::Noise`]. A miss is
//! kept per class in view: the colour key cannot tell two instances of a
//! class apart (they share a colour), so with one instance of a class, as a
//! benchmark's target usually is, a miss is a miss of that object.

use crate::palette::{Palette, Rgb};
use geosem_engine::{BBox, DetectError, Detection, Detector, RgbImage};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;

/// Noise and confidence settings. The default is noise-free.
#[derive(Debug, Clone, PartialEq)]
pub struct ColourKeyOptions {
    /// Regions smaller than this many pixels are not reported.
    pub min_pixels: u32,
    /// Per-channel tolerance when matching a pixel to a class colour
    /// (0: exact; the renderer paints objects exactly).
    pub tolerance: u8,
    /// Confidence of a large, unoccluded object.
    pub max_confidence: f32,
    /// Relative size (`sqrt(pixels) / height`) at which the size cue saturates.
    pub full_size: f32,
    /// Fraction of frames in which a visible object is not reported.
    pub miss_rate: f32,
    /// Mean length of one miss in frames (geometric, at least 1; 1: each
    /// frame is drawn on its own).
    pub miss_frames: f32,
    /// Probability per frame of one spurious detection.
    pub false_positive_rate: f32,
    /// Probability that a detection gets a wrong class.
    pub confusion_rate: f32,
    /// Seed of the noise RNG.
    pub seed: u64,
}

impl Default for ColourKeyOptions {
    fn default() -> Self {
        ColourKeyOptions {
            min_pixels: 4,
            tolerance: 0,
            max_confidence: 0.95,
            full_size: 0.15,
            miss_rate: 0.0,
            miss_frames: crate::noise::DEFAULT_MISS_FRAMES,
            false_positive_rate: 0.0,
            confusion_rate: 0.0,
            seed: 0,
        }
    }
}

impl ColourKeyOptions {
    /// These options with the rates of `noise` and the noise RNG seeded by `seed`.
    pub fn with_noise(self, noise: &crate::noise::Noise, seed: u64) -> ColourKeyOptions {
        ColourKeyOptions {
            miss_rate: noise.miss,
            miss_frames: noise.miss_frames,
            confusion_rate: noise.confusion,
            false_positive_rate: noise.false_positive,
            seed,
            ..self
        }
    }

    /// The noise these options carry.
    pub fn noise(&self) -> crate::noise::Noise {
        crate::noise::Noise {
            miss: self.miss_rate,
            miss_frames: self.miss_frames,
            confusion: self.confusion_rate,
            false_positive: self.false_positive_rate,
        }
    }

    /// Probability per frame that a miss starts for an object not being
    /// missed, so that the long-run missed fraction is `miss_rate` with
    /// misses of mean length `miss_frames`: `f = q m / (q m + 1 - q)`.
    fn miss_onset(&self) -> f32 {
        let (f, m) = (self.miss_rate.clamp(0.0, 1.0), self.miss_frames.max(1.0));
        if f >= 1.0 {
            return 1.0;
        }
        (f / (m * (1.0 - f) + f)).clamp(0.0, 1.0)
    }
}

/// Classes whose regions are hollow frames.
const FRAME_CLASSES: [&str; 2] = ["Door", "Opening"];

/// Colour-key detector over a [`Palette`]; implements the engine's [`Detector`].
pub struct ColourKeyDetector {
    palette: Palette,
    options: ColourKeyOptions,
    rng: ChaCha8Rng,
    /// Colour to class index + 1 (0: no class), memoised per colour.
    cache: HashMap<Rgb, u16>,
    /// Per class index: frames the current miss still lasts (0: none).
    missing: Vec<u32>,
    labels: Vec<u16>,
    stack: Vec<u32>,
}

/// One connected region of a class colour.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Region {
    class: usize,
    pixels: u32,
    x0: u32,
    y0: u32,
    x1: u32,
    y1: u32,
}

impl ColourKeyDetector {
    pub fn new(palette: Palette, options: ColourKeyOptions) -> ColourKeyDetector {
        let rng = ChaCha8Rng::seed_from_u64(options.seed);
        ColourKeyDetector {
            palette,
            options,
            rng,
            cache: HashMap::new(),
            missing: Vec::new(),
            labels: Vec::new(),
            stack: Vec::new(),
        }
    }

    /// The default palette, no noise.
    pub fn noise_free() -> ColourKeyDetector {
        ColourKeyDetector::new(Palette::default(), ColourKeyOptions::default())
    }

    pub fn options(&self) -> &ColourKeyOptions {
        &self.options
    }

    fn label_of(&mut self, c: Rgb) -> u16 {
        if let Some(&l) = self.cache.get(&c) {
            return l;
        }
        let tol = self.options.tolerance as i32;
        let l = match self.palette.class_of(c) {
            Some(class) => self
                .palette
                .class_index(class)
                .map(|i| i as u16 + 1)
                .unwrap_or(0),
            None if tol > 0 => self
                .palette
                .classes()
                .iter()
                .position(|(_, k)| (0..3).all(|i| (k[i] as i32 - c[i] as i32).abs() <= tol))
                .map(|i| i as u16 + 1)
                .unwrap_or(0),
            None => 0,
        };
        self.cache.insert(c, l);
        l
    }

    fn regions(&mut self, image: &RgbImage) -> Vec<Region> {
        let (w, h) = image.dimensions();
        let n = (w * h) as usize;
        self.labels.clear();
        self.labels.resize(n, 0);
        let mut last: Option<(Rgb, u16)> = None;
        for (k, p) in image.pixels().enumerate() {
            let c = p.0;
            let l = match last {
                Some((lc, ll)) if lc == c => ll,
                _ => {
                    let l = self.label_of(c);
                    last = Some((c, l));
                    l
                }
            };
            self.labels[k] = l;
        }
        // Flood fill; a visited pixel's label is set to 0.
        let mut out = Vec::new();
        for start in 0..n {
            let l = self.labels[start];
            if l == 0 {
                continue;
            }
            self.labels[start] = 0;
            self.stack.clear();
            self.stack.push(start as u32);
            let mut r = Region {
                class: l as usize - 1,
                pixels: 0,
                x0: u32::MAX,
                y0: u32::MAX,
                x1: 0,
                y1: 0,
            };
            while let Some(k) = self.stack.pop() {
                let (x, y) = (k % w, k / w);
                r.pixels += 1;
                r.x0 = r.x0.min(x);
                r.x1 = r.x1.max(x);
                r.y0 = r.y0.min(y);
                r.y1 = r.y1.max(y);
                let visit = |nk: u32, labels: &mut Vec<u16>, stack: &mut Vec<u32>| {
                    if labels[nk as usize] == l {
                        labels[nk as usize] = 0;
                        stack.push(nk);
                    }
                };
                if x > 0 {
                    visit(k - 1, &mut self.labels, &mut self.stack);
                }
                if x + 1 < w {
                    visit(k + 1, &mut self.labels, &mut self.stack);
                }
                if y > 0 {
                    visit(k - w, &mut self.labels, &mut self.stack);
                }
                if y + 1 < h {
                    visit(k + w, &mut self.labels, &mut self.stack);
                }
            }
            out.push(r);
        }
        out
    }

    /// Frames a new miss lasts: geometric on 1, 2, ... with mean
    /// `miss_frames` (no draw when the mean is 1).
    fn miss_length(&mut self) -> u32 {
        let m = self.options.miss_frames.max(1.0) as f64;
        if m <= 1.0 {
            return 1;
        }
        let stay = 1.0 - 1.0 / m;
        let u: f64 = self.rng.random::<f64>().max(f64::MIN_POSITIVE);
        (1.0 + (u.ln() / stay.ln()).floor()).clamp(1.0, 1.0e6) as u32
    }

    fn confidence(&self, r: &Region, w: u32, h: u32) -> f32 {
        let o = &self.options;
        let rel = (r.pixels as f32).sqrt() / h.max(1) as f32;
        let size = 0.4 + 0.6 * (rel / o.full_size.max(1e-6)).min(1.0);
        let bw = (r.x1 - r.x0 + 1) as f32;
        let bh = (r.y1 - r.y0 + 1) as f32;
        let class = self.palette.classes()[r.class].0.as_str();
        let fill = if FRAME_CLASSES.contains(&class) {
            1.0
        } else {
            (r.pixels as f32 / (bw * bh)).min(1.0)
        };
        let cut = r.x0 == 0 || r.x1 + 1 >= w || r.y0 == 0 || r.y1 + 1 >= h;
        let occlusion = (0.6 + 0.4 * fill) * if cut { 0.9 } else { 1.0 };
        (o.max_confidence * size * occlusion).clamp(0.0, 1.0)
    }
}

impl Detector for ColourKeyDetector {
    fn name(&self) -> &str {
        "colour-key"
    }

    fn detect(&mut self, image: &RgbImage) -> Result<Vec<Detection>, DetectError> {
        let (w, h) = image.dimensions();
        if w < 2 || h < 2 {
            return Err(DetectError::ImageTooSmall {
                width: w,
                height: h,
                min_width: 2,
                min_height: 2,
            });
        }
        let regions = self.regions(image);
        let n_classes = self.palette.classes().len();
        let mut out = Vec::new();
        let onset = self.options.miss_onset();
        if self.options.miss_rate > 0.0 && self.missing.len() != n_classes {
            self.missing.resize(n_classes, 0);
        }
        let min_pixels = self.options.min_pixels;
        for r in regions.iter().filter(|r| r.pixels >= min_pixels) {
            let confidence = self.confidence(r, w, h);
            let mut class = r.class;
            if self.options.miss_rate > 0.0 {
                if self.missing[r.class] > 0 {
                    continue;
                }
                if self.rng.random::<f32>() < onset {
                    let frames = self.miss_length();
                    self.missing[r.class] = frames;
                    continue;
                }
            }
            if self.options.confusion_rate > 0.0
                && n_classes > 1
                && self.rng.random::<f32>() < self.options.confusion_rate
            {
                let other = self.rng.random_range(0..n_classes - 1);
                class = if other >= class { other + 1 } else { other };
            }
            out.push(Detection {
                class: self.palette.classes()[class].0.clone(),
                confidence,
                bbox: BBox::new(
                    r.x0 as f32,
                    r.y0 as f32,
                    (r.x1 + 1) as f32,
                    (r.y1 + 1) as f32,
                ),
            });
        }
        if self.options.false_positive_rate > 0.0
            && n_classes > 0
            && self.rng.random::<f32>() < self.options.false_positive_rate
        {
            let class = self.rng.random_range(0..n_classes);
            let bw = self.rng.random_range(4.0..(w as f32 * 0.3).max(5.0));
            let bh = self.rng.random_range(4.0..(h as f32 * 0.3).max(5.0));
            let x0 = self.rng.random_range(0.0..(w as f32 - bw).max(1.0));
            let y0 = self.rng.random_range(0.0..(h as f32 - bh).max(1.0));
            out.push(Detection {
                class: self.palette.classes()[class].0.clone(),
                confidence: self.rng.random_range(0.3..0.7),
                bbox: BBox::new(x0, y0, x0 + bw, y0 + bh),
            });
        }
        // A frame has passed for every miss, in view or not.
        for m in self.missing.iter_mut() {
            *m = m.saturating_sub(1);
        }
        // Highest confidence first; ties by position, so output is deterministic.
        out.sort_by(|a, b| {
            b.confidence
                .total_cmp(&a.confidence)
                .then(a.bbox.x0.total_cmp(&b.bbox.x0))
                .then(a.bbox.y0.total_cmp(&b.bbox.y0))
        });
        Ok(out)
    }
}
