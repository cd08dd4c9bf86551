//! The model-free floor estimator: the floor is what looks like the floor
//! right in front of the robot.
//!
//! 1. A reference region at the bottom of the image (the bottom
//!    [`AppearanceConfig::reference_rows`] of the rows, the middle
//!    [`AppearanceConfig::reference_width`] of the columns) is taken to be
//!    floor. Its pixels give a colour model and a texture model:
//!    - colour: a histogram of log-chromaticity (`ln r/g`, `ln b/g`), which
//!      shading and distance do not change, and the range of log-intensity,
//!      widened by [`AppearanceConfig::darker`] and
//!      [`AppearanceConfig::brighter`] for lighting that differs further away;
//!    - texture: a histogram of the local gradient (`|dI/dx| + |dI/dy|`).
//!
//!    The floor never rises above the horizon (a row of the camera
//!    geometry). Reference pixels coloured like the image above it (walls,
//!    the ceiling) are left out of a new model, and a model that still
//!    calls more than [`AppearanceConfig::above_horizon`] of the image
//!    above the horizon floor was learnt from an obstacle: the robot facing
//!    a wall up close sees no floor at all. It is not taken; until one is,
//!    no floor is seen.
//! 2. The models are remembered across frames: a reference that does not
//!    look like the remembered floor (an obstacle right in front, the robot
//!    facing a wall) leaves them as they were, and only the reference
//!    pixels that match update them, so an object at the bottom of the image
//!    does not become floor. [`AppearanceConfig::relearn_frames`] such frames
//!    in a row relearn from the reference (the robot drove onto another
//!    floor).
//! 3. Per column, from the bottom up, a pixel is floor when its colour and
//!    its texture both have support in the models, or its texture is at
//!    least as rough as the reference's median: further away perspective
//!    packs more of the floor's pattern (grout, plank joints, grain) into a
//!    pixel, so the far floor is rougher than the near floor it was learnt
//!    from, never smoother; the floor ends where
//!    [`AppearanceConfig::min_run`] non-floor pixels in a row begin (grout
//!    lines and noise are shorter).
//! 4. The boundary row becomes metres with the camera geometry.
//!
//! Limits: an obstacle that looks like the floor (same colour and texture)
//! is floor; a floor that changes colour (a rug) ends the free space there;
//! an obstacle at the bottom of the image on the first frame is learnt as
//! floor until it leaves the reference.

use crate::geometry::{per_area, CameraGeometry};
use crate::{floor_top, frame_key, FreeSpaceError};
use geosem_engine::{FreeSpace, FreeSpaceEstimator, RgbImage, SceneLayout};
use std::sync::Mutex;

/// Settings of [`AppearanceFreeSpace`]; the defaults suit a 320x240 camera.
#[derive(Debug, Clone, PartialEq)]
pub struct AppearanceConfig {
    /// Fraction of the rows, at the bottom, that is the reference region.
    pub reference_rows: f32,
    /// Fraction of the columns, centred, that is the reference region.
    pub reference_width: f32,
    /// Width of a chromaticity bin (log ratio).
    pub chroma_bin: f32,
    /// A colour is floor when its chromaticity bin and neighbours hold at
    /// least this fraction of the reference pixels.
    pub chroma_support: f32,
    /// How much darker (log-intensity) than the darkest reference pixels
    /// the floor may be further away.
    pub darker: f32,
    /// How much brighter than the brightest reference pixels.
    pub brighter: f32,
    /// A texture is floor when its gradient bin and neighbours hold at least
    /// this fraction of the reference pixels.
    pub texture_support: f32,
    /// Non-floor pixels in a row that end the floor in a column.
    pub min_run: u32,
    /// Fraction of the reference pixels that must match the remembered
    /// floor for the reference to update it.
    pub agreement: f32,
    /// Frames in a row of a reference unlike the remembered floor after
    /// which the floor is learnt anew from the reference.
    pub relearn_frames: u32,
    /// How much of the remembered models one frame replaces (0..1].
    pub update: f32,
    /// The percentile of column distances reported per scene area.
    pub percentile: f32,
    /// A model learnt from the reference is refused when it calls more than
    /// this fraction of the pixels above the horizon floor.
    pub above_horizon: f32,
}

impl Default for AppearanceConfig {
    fn default() -> Self {
        AppearanceConfig {
            reference_rows: 0.1,
            reference_width: 0.6,
            chroma_bin: 0.02,
            chroma_support: 0.004,
            darker: 0.45,
            brighter: 0.2,
            texture_support: 0.01,
            min_run: 3,
            agreement: 0.5,
            relearn_frames: 8,
            update: 0.2,
            percentile: 0.1,
            above_horizon: 0.2,
        }
    }
}

impl AppearanceConfig {
    /// Checks every setting's range.
    pub fn validate(&self) -> Result<(), FreeSpaceError> {
        let unit = [
            ("reference_rows", self.reference_rows),
            ("reference_width", self.reference_width),
            ("update", self.update),
        ];
        for (what, value) in unit {
            if !(value > 0.0 && value <= 1.0) {
                return Err(FreeSpaceError::BadConfig {
                    what,
                    value,
                    why: "not in (0, 1]",
                });
            }
        }
        let fractions = [
            ("chroma_support", self.chroma_support),
            ("texture_support", self.texture_support),
            ("agreement", self.agreement),
            ("percentile", self.percentile),
            ("above_horizon", self.above_horizon),
        ];
        for (what, value) in fractions {
            if !(0.0..=1.0).contains(&value) {
                return Err(FreeSpaceError::BadConfig {
                    what,
                    value,
                    why: "not in [0, 1]",
                });
            }
        }
        for (what, value) in [
            ("chroma_bin", self.chroma_bin),
            ("darker", self.darker),
            ("brighter", self.brighter),
        ] {
            if !(value.is_finite() && value >= 0.0) || (what == "chroma_bin" && value <= 0.0) {
                return Err(FreeSpaceError::BadConfig {
                    what,
                    value,
                    why: "not a positive finite number",
                });
            }
        }
        Ok(())
    }
}

/// Chromaticity bins per axis (the log ratio is clamped to the range).
const CHROMA_BINS: usize = 160;
/// Gradient bins: |dI/dx| + |dI/dy| in intensity units, ends of each bin.
const GRADIENT_EDGES: [u32; 15] = [1, 2, 3, 4, 5, 6, 8, 10, 13, 17, 22, 29, 38, 50, 70];
const GRADIENT_BINS: usize = GRADIENT_EDGES.len() + 1;

/// The floor's remembered appearance.
#[derive(Debug, Clone)]
struct Model {
    /// Chromaticity histogram, normalised to sum 1.
    chroma: Vec<f32>,
    /// Gradient histogram, normalised to sum 1.
    texture: [f32; GRADIENT_BINS],
    /// The median gradient bin: rougher is always the floor's texture.
    rough: usize,
    /// Log-intensity range of the reference (1st and 99th percentile).
    lo: f32,
    hi: f32,
}

#[derive(Debug, Default)]
struct State {
    model: Option<Model>,
    /// Reference frames in a row that did not match the model.
    unlike: u32,
    /// The last image's fingerprint and columns (estimate and columns are
    /// called on the same frame).
    last: Option<(u64, Vec<f32>)>,
}

/// The appearance-based floor estimator; implements the engine's
/// [`FreeSpaceEstimator`]. It remembers the floor across frames: use one
/// per camera stream.
#[derive(Debug)]
pub struct AppearanceFreeSpace {
    pub camera: CameraGeometry,
    config: AppearanceConfig,
    state: Mutex<State>,
    /// ln(i + 1) for i in 0..=765.
    ln: Vec<f32>,
}

/// Pixel features at one point.
struct Features {
    chroma: usize,
    log_i: f32,
    gradient: usize,
}

impl AppearanceFreeSpace {
    /// The estimator with `config` (see [`AppearanceConfig::validate`];
    /// an invalid config is replaced by the default).
    pub fn new(camera: CameraGeometry, config: AppearanceConfig) -> AppearanceFreeSpace {
        let config = if config.validate().is_ok() {
            config
        } else {
            AppearanceConfig::default()
        };
        AppearanceFreeSpace {
            camera,
            config,
            state: Mutex::new(State::default()),
            ln: (0..=765).map(|i| ((i + 1) as f32).ln()).collect(),
        }
    }

    /// The estimator, refusing an invalid config.
    pub fn try_new(
        camera: CameraGeometry,
        config: AppearanceConfig,
    ) -> Result<AppearanceFreeSpace, FreeSpaceError> {
        config.validate()?;
        Ok(AppearanceFreeSpace::new(camera, config))
    }

    pub fn config(&self) -> &AppearanceConfig {
        &self.config
    }

    /// Forgets the remembered floor.
    pub fn reset(&self) {
        if let Ok(mut s) = self.state.lock() {
            *s = State::default();
        }
    }

    fn features(&self, image: &RgbImage, u: u32, v: u32) -> Features {
        let (w, h) = image.dimensions();
        let p = image.get_pixel(u, v).0;
        let sum = |q: [u8; 3]| q[0] as u32 + q[1] as u32 + q[2] as u32;
        let s = sum(p);
        let right = sum(image.get_pixel((u + 1).min(w - 1), v).0);
        let down = sum(image.get_pixel(u, (v + 1).min(h - 1)).0);
        let g = (s.abs_diff(right) + s.abs_diff(down)) / 3;
        let gradient = GRADIENT_EDGES
            .iter()
            .position(|&e| g < e)
            .unwrap_or(GRADIENT_BINS - 1);
        let ln = |c: u8| self.ln[c as usize];
        let half = (CHROMA_BINS / 2) as f32;
        let bin = |x: f32| {
            ((x / self.config.chroma_bin + half)
                .floor()
                .clamp(0.0, (CHROMA_BINS - 1) as f32)) as usize
        };
        let (a, b) = (ln(p[0]) - ln(p[1]), ln(p[2]) - ln(p[1]));
        Features {
            chroma: bin(a) * CHROMA_BINS + bin(b),
            log_i: self.ln[s as usize] - 3f32.ln(),
            gradient,
        }
    }

    /// The reference region's pixel rectangle (u0..u1, v0..h).
    fn reference(&self, w: u32, h: u32) -> (u32, u32, u32) {
        let rows = ((h as f32 * self.config.reference_rows).round() as u32).clamp(1, h);
        let cols = ((w as f32 * self.config.reference_width).round() as u32).clamp(1, w);
        let u0 = (w - cols) / 2;
        (u0, u0 + cols, h - rows)
    }

    fn learn(
        &self,
        image: &RgbImage,
        keep: impl Fn(&Features) -> bool,
    ) -> Option<(Model, usize, usize)> {
        let (w, h) = image.dimensions();
        let (u0, u1, v0) = self.reference(w, h);
        let mut chroma = vec![0f32; CHROMA_BINS * CHROMA_BINS];
        let mut texture = [0f32; GRADIENT_BINS];
        let mut intensities = Vec::new();
        let mut total = 0usize;
        for v in v0..h {
            for u in u0..u1 {
                total += 1;
                let f = self.features(image, u, v);
                if !keep(&f) {
                    continue;
                }
                chroma[f.chroma] += 1.0;
                texture[f.gradient] += 1.0;
                intensities.push(f.log_i);
            }
        }
        let n = intensities.len();
        if n == 0 {
            return None;
        }
        intensities.sort_by(f32::total_cmp);
        let q = |p: f32| intensities[((n - 1) as f32 * p).round() as usize];
        let inv = 1.0 / n as f32;
        chroma.iter_mut().for_each(|c| *c *= inv);
        texture.iter_mut().for_each(|c| *c *= inv);
        let texture = smooth_1d(&texture);
        Some((
            Model {
                chroma: smooth_2d(&chroma),
                rough: median_bin(&texture),
                texture,
                lo: q(0.01),
                hi: q(0.99),
            },
            n,
            total,
        ))
    }

    fn is_floor(&self, m: &Model, f: &Features) -> bool {
        m.chroma[f.chroma] >= self.config.chroma_support
            && (f.gradient >= m.rough || m.texture[f.gradient] >= self.config.texture_support)
            && f.log_i >= m.lo - self.config.darker
            && f.log_i <= m.hi + self.config.brighter
    }

    /// The rows above the horizon, with a row to spare: never floor.
    fn above_rows(&self, w: u32, h: u32) -> u32 {
        let f = self.camera.focal_px(w);
        let horizon = h as f32 * 0.5 + f * self.camera.pitch.to_radians().tan();
        (horizon - 1.0).floor().clamp(0.0, h as f32) as u32
    }

    /// Whether `m` leaves the image above the horizon mostly unlike the
    /// floor; true when no row is above it.
    fn below_horizon(&self, m: &Model, image: &RgbImage) -> bool {
        let (w, h) = image.dimensions();
        let (mut n, mut floor) = (0u32, 0u32);
        for v in (0..self.above_rows(w, h)).step_by(2) {
            for u in (0..w).step_by(2) {
                n += 1;
                floor += u32::from(self.is_floor(m, &self.features(image, u, v)));
            }
        }
        n == 0 || floor as f32 <= self.config.above_horizon * n as f32
    }

    /// A model from the reference region, if it can be floor. Reference
    /// pixels coloured like the image above the horizon (walls, the
    /// ceiling, tall furniture: never floor) are left out, so a wall in a
    /// corner of the reference does not spoil the floor beside it.
    fn learn_anew(&self, image: &RgbImage) -> Option<Model> {
        let (w, h) = image.dimensions();
        let mut above = vec![0f32; CHROMA_BINS * CHROMA_BINS];
        let mut n = 0usize;
        for v in (0..self.above_rows(w, h)).step_by(2) {
            for u in (0..w).step_by(2) {
                above[self.features(image, u, v).chroma] += 1.0;
                n += 1;
            }
        }
        let above = (n > 0).then(|| {
            let inv = 1.0 / n as f32;
            smooth_2d(&above.iter().map(|c| c * inv).collect::<Vec<_>>())
        });
        let not_above = |f: &Features| {
            above
                .as_ref()
                .is_none_or(|a| a[f.chroma] < self.config.chroma_support)
        };
        self.learn(image, not_above)
            .filter(|(_, kept, total)| *kept * 10 >= *total)
            .map(|(m, _, _)| m)
            .filter(|m| self.below_horizon(m, image))
    }

    /// The remembered model after seeing `image`'s reference region.
    fn update(&self, state: &mut State, image: &RgbImage) {
        let Some(old) = state.model.clone() else {
            state.model = self.learn_anew(image);
            return;
        };
        match self.learn(image, |f| self.is_floor(&old, f)) {
            Some((fresh, n, total)) if n as f32 >= self.config.agreement * total as f32 => {
                state.unlike = 0;
                let k = self.config.update;
                let mix = |a: f32, b: f32| a * (1.0 - k) + b * k;
                let mut m = old;
                m.chroma
                    .iter_mut()
                    .zip(&fresh.chroma)
                    .for_each(|(a, b)| *a = mix(*a, *b));
                m.texture
                    .iter_mut()
                    .zip(&fresh.texture)
                    .for_each(|(a, b)| *a = mix(*a, *b));
                m.rough = median_bin(&m.texture);
                m.lo = mix(m.lo, fresh.lo);
                m.hi = mix(m.hi, fresh.hi);
                state.model = Some(m);
            }
            _ => {
                state.unlike += 1;
                if state.unlike >= self.config.relearn_frames {
                    state.unlike = 0;
                    if let Some(m) = self.learn_anew(image) {
                        state.model = Some(m);
                    }
                }
            }
        }
    }

    /// The floor boundary per column: the top floor row seen from the
    /// bottom up (`height`: no floor at the bottom, 0: floor to the top).
    /// Updates the remembered floor.
    pub fn floor_rows(&self, image: &RgbImage) -> Result<Vec<u32>, FreeSpaceError> {
        let (w, h) = image.dimensions();
        if w == 0 || h == 0 {
            return Err(FreeSpaceError::EmptyImage {
                width: w,
                height: h,
            });
        }
        let min = self.config.min_run + 2;
        if w < 2 || h < min {
            return Err(FreeSpaceError::ImageTooSmall {
                width: w,
                height: h,
                min_width: 2,
                min_height: min,
            });
        }
        let mut state = self
            .state
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        self.update(&mut state, image);
        let Some(model) = state.model.as_ref() else {
            return Ok(vec![h; w as usize]);
        };
        Ok((0..w)
            .map(|u| {
                floor_top(h, self.config.min_run, |v| {
                    self.is_floor(model, &self.features(image, u, v))
                })
            })
            .collect())
    }

    /// Free floor per column, metres along the column's bearing (0: no floor
    /// at the bottom, INFINITY: floor to the top or the horizon).
    pub fn try_columns(&self, image: &RgbImage) -> Result<Vec<f32>, FreeSpaceError> {
        let key = frame_key(image);
        if let Ok(s) = self.state.lock() {
            if let Some((k, cols)) = &s.last {
                if *k == key {
                    return Ok(cols.clone());
                }
            }
        }
        let (w, h) = image.dimensions();
        let rows = self.floor_rows(image)?;
        let cols = self.camera.distances_of_rows(&rows, w, h)?;
        if let Ok(mut s) = self.state.lock() {
            s.last = Some((key, cols.clone()));
        }
        Ok(cols)
    }
}

impl FreeSpaceEstimator for AppearanceFreeSpace {
    /// Per area, the percentile of the column distances; every area open
    /// (INFINITY, nothing known) when the image cannot be read.
    fn estimate(&self, image: &RgbImage, layout: &SceneLayout) -> FreeSpace {
        match self.try_columns(image) {
            Ok(cols) => per_area(&cols, image.width(), layout, self.config.percentile),
            Err(_) => FreeSpace {
                per_area: vec![f32::INFINITY; layout.areas.len()],
            },
        }
    }
    /// Empty (no floor grid) when the image cannot be read.
    fn columns(&self, image: &RgbImage) -> Vec<f32> {
        self.try_columns(image).unwrap_or_default()
    }
}

fn smooth_2d(h: &[f32]) -> Vec<f32> {
    let n = CHROMA_BINS as i32;
    let mut out = vec![0f32; h.len()];
    for a in 0..n {
        for b in 0..n {
            let c = h[(a * n + b) as usize];
            if c == 0.0 {
                continue;
            }
            for da in -1..=1 {
                for db in -1..=1 {
                    let (x, y) = (a + da, b + db);
                    if (0..n).contains(&x) && (0..n).contains(&y) {
                        out[(x * n + y) as usize] += c;
                    }
                }
            }
        }
    }
    out
}

/// The first bin at which the histogram's running sum reaches half of it.
fn median_bin(h: &[f32; GRADIENT_BINS]) -> usize {
    let half = h.iter().sum::<f32>() * 0.5;
    let mut sum = 0.0;
    h.iter()
        .position(|&c| {
            sum += c;
            sum >= half
        })
        .unwrap_or(GRADIENT_BINS - 1)
}

fn smooth_1d(h: &[f32; GRADIENT_BINS]) -> [f32; GRADIENT_BINS] {
    let mut out = [0f32; GRADIENT_BINS];
    for (i, o) in out.iter_mut().enumerate() {
        let lo = i.saturating_sub(1);
        let hi = (i + 1).min(GRADIENT_BINS - 1);
        *o = h[lo..=hi].iter().sum();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> CameraGeometry {
        CameraGeometry::new(0.8, -20.0, 70.0).unwrap()
    }

    /// A textured brown floor below `boundary(u)`, a flat beige wall above,
    /// darker with distance: per-pixel noise from a hash.
    fn scene(w: u32, h: u32, boundary: impl Fn(u32) -> u32) -> RgbImage {
        RgbImage::from_fn(w, h, |u, v| {
            let n = ((u.wrapping_mul(73_856_093) ^ v.wrapping_mul(19_349_663)) % 17) as f32 / 16.0;
            if v >= boundary(u) {
                let k = (0.75 + 0.25 * v as f32 / h as f32) * (0.9 + 0.2 * n);
                image::Rgb([(112.0 * k) as u8, (96.0 * k) as u8, (84.0 * k) as u8])
            } else {
                let k = 0.98 + 0.02 * n;
                image::Rgb([(204.0 * k) as u8, (188.0 * k) as u8, (160.0 * k) as u8])
            }
        })
    }

    #[test]
    fn a_floor_of_known_boundary_is_recovered_per_column() {
        let (w, h) = (320, 240);
        let boundary = |u: u32| 110 + u / 8; // a slanted wall foot, rows 110..150
        let img = scene(w, h, boundary);
        let est = AppearanceFreeSpace::new(camera(), AppearanceConfig::default());
        let rows = est.floor_rows(&img).unwrap();
        for (u, &r) in rows.iter().enumerate() {
            let want = boundary(u as u32);
            assert!(r.abs_diff(want) <= 1, "column {u}: row {r}, want {want}");
        }
        let cols = est.try_columns(&img).unwrap();
        let truth = camera()
            .distances_of_rows(&(0..w).map(boundary).collect::<Vec<_>>(), w, h)
            .unwrap();
        for (u, (a, b)) in cols.iter().zip(&truth).enumerate() {
            assert!((a - b).abs() <= 0.05 * b, "column {u}: {a} m, want {b} m");
        }
    }

    #[test]
    fn an_obstacle_of_another_colour_on_the_floor_ends_the_floor() {
        let (w, h) = (160, 120);
        let mut img = scene(w, h, |_| 50);
        // A blue box standing on the floor at rows 70..90, columns 60..100.
        for v in 40..90 {
            for u in 60..100 {
                img.put_pixel(u, v, image::Rgb([0, 90, 200]));
            }
        }
        let est = AppearanceFreeSpace::new(camera(), AppearanceConfig::default());
        let rows = est.floor_rows(&img).unwrap();
        assert!(rows[80].abs_diff(90) <= 1, "box column: {}", rows[80]);
        assert!(rows[10].abs_diff(50) <= 1, "wall column: {}", rows[10]);
    }

    #[test]
    fn an_obstacle_covering_the_reference_does_not_become_floor() {
        let (w, h) = (160, 120);
        let est = AppearanceFreeSpace::new(camera(), AppearanceConfig::default());
        est.floor_rows(&scene(w, h, |_| 50)).unwrap();
        // Now a wall fills the whole view: no floor at the bottom.
        let wall = scene(w, h, |_| h);
        let rows = est.floor_rows(&wall).unwrap();
        assert!(rows.iter().all(|&r| r == h), "{rows:?}");
        let cols = est.try_columns(&wall).unwrap();
        assert!(cols.iter().all(|&d| d == 0.0));
    }

    #[test]
    fn a_wall_up_close_on_the_first_frame_is_not_learnt_as_floor() {
        let (w, h) = (160, 120);
        let est = AppearanceFreeSpace::new(camera(), AppearanceConfig::default());
        let wall = scene(w, h, |_| h);
        let rows = est.floor_rows(&wall).unwrap();
        assert!(rows.iter().all(|&r| r == h), "no floor in view: {rows:?}");
        // The floor seen next is learnt.
        let rows = est.floor_rows(&scene(w, h, |_| 50)).unwrap();
        assert!(rows.iter().all(|&r| r.abs_diff(50) <= 1), "{rows:?}");
    }

    #[test]
    fn empty_and_tiny_images_are_typed_errors_not_panics() {
        let est = AppearanceFreeSpace::new(camera(), AppearanceConfig::default());
        assert_eq!(
            est.try_columns(&RgbImage::new(0, 0)),
            Err(FreeSpaceError::EmptyImage {
                width: 0,
                height: 0
            })
        );
        assert!(matches!(
            est.try_columns(&RgbImage::new(1, 100)),
            Err(FreeSpaceError::ImageTooSmall { .. })
        ));
        assert!(matches!(
            est.try_columns(&RgbImage::new(100, 2)),
            Err(FreeSpaceError::ImageTooSmall { .. })
        ));
        // Through the engine's trait: nothing known, no panic.
        let layout = SceneLayout::default();
        assert!(est.columns(&RgbImage::new(0, 0)).is_empty());
        let fs = est.estimate(&RgbImage::new(0, 0), &layout);
        assert!(fs.per_area.iter().all(|d| d.is_infinite()));
    }

    #[test]
    fn a_bad_config_is_refused() {
        let bad = AppearanceConfig {
            reference_rows: 0.0,
            ..AppearanceConfig::default()
        };
        assert!(matches!(
            AppearanceFreeSpace::try_new(camera(), bad),
            Err(FreeSpaceError::BadConfig {
                what: "reference_rows",
                ..
            })
        ));
    }
}
