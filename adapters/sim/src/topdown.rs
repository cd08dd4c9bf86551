//! A top-down picture of a world and an episode: rooms tinted by zone,
//! walls (dark), door frames and openings in their class colours with their
//! gaps open, objects as footprints in their class colours (things on
//! supports drawn over them, with a dark outline), the robot's trajectory,
//! the start pose (green) and end pose (red) with a heading tick, and
//! landmark markers whose colour runs from blue (low score) to red (high).
//! North (+y) is up. No text: colours are the legend.

use crate::geometry::{point_segment_distance, Obb, Vec2};
use crate::palette::{Palette, Rgb};
use crate::scene::{PieceKind, Scene};
use crate::world::{World, Zone};
use geosem_engine::RgbImage;

/// What to draw over the world.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overlay {
    /// Robot positions in world metres, in order.
    pub trajectory: Vec<(f32, f32)>,
    /// Start pose `(x, y, yaw radians)`.
    pub start: Option<(f32, f32, f32)>,
    /// End pose `(x, y, yaw radians)`.
    pub end: Option<(f32, f32, f32)>,
    /// Landmarks `(x, y, score)`, score in 0..1 (clamped).
    pub landmarks: Vec<(f32, f32, f32)>,
}

/// Pastel tint of a zone.
pub fn zone_tint(z: Zone) -> Rgb {
    match z {
        Zone::Kitchen => [255, 236, 200],
        Zone::LivingRoom => [220, 240, 220],
        Zone::DiningRoom => [240, 225, 240],
        Zone::Bedroom => [215, 225, 250],
        Zone::Bathroom => [205, 240, 245],
        Zone::Office => [235, 235, 215],
        Zone::Corridor => [225, 225, 225],
        Zone::VideoConferenceRoom => [250, 215, 215],
        Zone::Pantry => [245, 245, 190],
        Zone::SecurityRoom => [250, 200, 170],
        Zone::Hallway => [230, 230, 235],
        Zone::Storage => [215, 205, 195],
    }
}

/// Blue (0) to red (1) through purple.
pub fn score_colour(score: f32) -> Rgb {
    let s = if score.is_finite() {
        score.clamp(0.0, 1.0)
    } else {
        0.0
    };
    [(255.0 * s) as u8, 40, (255.0 * (1.0 - s)) as u8]
}

/// Renders the world at `px_per_m` pixels per metre (clamped to 4..200).
pub fn top_down(
    world: &World,
    scene: &Scene,
    palette: &Palette,
    overlay: &Overlay,
    px_per_m: f32,
) -> RgbImage {
    let scale = if px_per_m.is_finite() {
        px_per_m.clamp(4.0, 200.0)
    } else {
        40.0
    };
    let (mut lo, mut hi) = world.bounds();
    if !(lo.x.is_finite() && hi.x.is_finite()) {
        lo = Vec2::ZERO;
        hi = Vec2::splat(1.0);
    }
    let margin = 0.5;
    lo -= Vec2::splat(margin);
    hi += Vec2::splat(margin);
    let w = (((hi.x - lo.x) * scale).ceil() as u32).clamp(16, 4096);
    let h = (((hi.y - lo.y) * scale).ceil() as u32).clamp(16, 4096);
    let mut c = Canvas {
        img: RgbImage::from_pixel(w, h, image::Rgb([250, 250, 250])),
        lo,
        scale,
    };
    for room in &world.rooms {
        c.polygon(&room.outline(), zone_tint(room.zone));
    }
    // Walls and frames, then floor objects, then supported ones.
    let dark: Rgb = [60, 60, 60];
    for p in scene.pieces.iter() {
        match p.kind {
            PieceKind::Wall if p.collider => c.obb(&p.footprint, dark),
            PieceKind::Door(_) | PieceKind::Opening(_) if p.collider => {
                let col = palette.colour(if matches!(p.kind, PieceKind::Door(_)) {
                    "Door"
                } else {
                    "Opening"
                });
                c.obb(&p.footprint, col.unwrap_or(dark));
            }
            _ => {}
        }
    }
    let mut objects: Vec<(f32, usize)> = scene
        .pieces
        .iter()
        .enumerate()
        .filter(|(_, p)| matches!(p.kind, PieceKind::Object(_)))
        .map(|(i, p)| (p.z0, i))
        .collect();
    objects.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (_, i) in objects {
        let p = &scene.pieces[i];
        if let PieceKind::Object(oi) = p.kind {
            let col = world
                .objects
                .get(oi)
                .and_then(|o| palette.colour(&o.class))
                .unwrap_or([128, 128, 128]);
            c.obb(&p.footprint, col);
            c.obb_outline(&p.footprint, [30, 30, 30]);
        }
    }
    for pair in overlay.trajectory.windows(2) {
        c.line(
            Vec2::new(pair[0].0, pair[0].1),
            Vec2::new(pair[1].0, pair[1].1),
            0.04,
            [20, 20, 200],
        );
    }
    for &(x, y, s) in &overlay.landmarks {
        c.disc(Vec2::new(x, y), 0.12, [0, 0, 0]);
        c.disc(Vec2::new(x, y), 0.09, score_colour(s));
    }
    for (pose, col) in [(overlay.start, [0, 170, 0]), (overlay.end, [220, 0, 0])] {
        if let Some((x, y, yaw)) = pose {
            let p = Vec2::new(x, y);
            c.disc(p, world.robot.radius, col);
            c.line(
                p,
                p + Vec2::new(yaw.cos(), yaw.sin()) * (world.robot.radius * 1.8),
                0.05,
                [0, 0, 0],
            );
        }
    }
    c.img
}

struct Canvas {
    img: RgbImage,
    lo: Vec2,
    scale: f32,
}

impl Canvas {
    /// World point of a pixel's centre.
    fn world(&self, x: u32, y: u32) -> Vec2 {
        let h = self.img.height() as f32;
        Vec2::new(
            self.lo.x + (x as f32 + 0.5) / self.scale,
            self.lo.y + (h - y as f32 - 0.5) / self.scale,
        )
    }

    /// Pixel bounds covering a world-space box.
    fn pixel_range(&self, a: Vec2, b: Vec2) -> (u32, u32, u32, u32) {
        let (w, h) = (self.img.width() as f32, self.img.height() as f32);
        let x0 = ((a.x - self.lo.x) * self.scale).floor().clamp(0.0, w) as u32;
        let x1 = ((b.x - self.lo.x) * self.scale).ceil().clamp(0.0, w) as u32;
        let y0 = (h - (b.y - self.lo.y) * self.scale).floor().clamp(0.0, h) as u32;
        let y1 = (h - (a.y - self.lo.y) * self.scale).ceil().clamp(0.0, h) as u32;
        (x0, x1, y0, y1)
    }

    fn fill(&mut self, a: Vec2, b: Vec2, col: Rgb, inside: impl Fn(Vec2) -> bool) {
        let (x0, x1, y0, y1) = self.pixel_range(a, b);
        for y in y0..y1 {
            for x in x0..x1 {
                if inside(self.world(x, y)) {
                    self.img.put_pixel(x, y, image::Rgb(col));
                }
            }
        }
    }

    fn polygon(&mut self, poly: &[Vec2], col: Rgb) {
        if poly.len() < 3 {
            return;
        }
        let lo = poly
            .iter()
            .fold(Vec2::splat(f32::INFINITY), |a, p| a.min(*p));
        let hi = poly
            .iter()
            .fold(Vec2::splat(f32::NEG_INFINITY), |a, p| a.max(*p));
        self.fill(lo, hi, col, |p| crate::geometry::point_in_polygon(p, poly));
    }

    fn obb(&mut self, b: &Obb, col: Rgb) {
        // Keep thin things (books, signs) at least a pixel wide.
        let min_half = 0.5 / self.scale;
        let grown = Obb {
            half: b.half.max(Vec2::splat(min_half)),
            ..*b
        };
        let (lo, hi) = grown.aabb();
        self.fill(lo, hi, col, |p| grown.contains(p));
    }

    fn obb_outline(&mut self, b: &Obb, col: Rgb) {
        let k = b.corners();
        for i in 0..4 {
            self.line(k[i], k[(i + 1) % 4], 0.5 / self.scale, col);
        }
    }

    fn line(&mut self, a: Vec2, b: Vec2, width: f32, col: Rgb) {
        let r = (width * 0.5).max(0.5 / self.scale);
        let lo = a.min(b) - Vec2::splat(r);
        let hi = a.max(b) + Vec2::splat(r);
        self.fill(lo, hi, col, |p| point_segment_distance(p, a, b) <= r);
    }

    fn disc(&mut self, c: Vec2, r: f32, col: Rgb) {
        self.fill(c - Vec2::splat(r), c + Vec2::splat(r), col, |p| {
            (p - c).length() <= r
        });
    }
}
