//! A top-down picture of a world and an episode, readable without the
//! code: rooms tinted by zone and labelled with their zone and id, walls
//! (dark), door frames and openings in their class colours with their gaps
//! open, objects as footprints in their class colours (things on supports
//! drawn over them, with a dark outline), the target's instances ringed and
//! labelled, the robot's trajectory, the start pose (green) and end pose
//! (red) with a heading tick, landmark markers from blue (low score) to red
//! (high), a scale bar, and beside the map a legend of every colour used
//! with the landmark-score colour bar. North (+y) is up.
//!
//! [`top_down_map`] is the map alone with its [`MapTransform`], for viewers
//! that draw their own overlay and legend (the browser viewer).

use crate::geometry::{point_segment_distance, Obb, Vec2};
use crate::palette::{Palette, Rgb};
use crate::scene::{PieceKind, Scene};
use crate::text;
use crate::world::{World, Zone};
use geosem_engine::RgbImage;
use serde::Serialize;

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
    /// The class searched for: its instances are ringed and labelled.
    pub target: Option<String>,
}

/// Where a world point lands in a [`top_down_map`] picture:
/// `px = (x - lo_x) * px_per_m`, `py = height - (y - lo_y) * px_per_m`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MapTransform {
    pub lo_x: f32,
    pub lo_y: f32,
    pub px_per_m: f32,
    /// Height of the map in pixels.
    pub height: u32,
}

impl MapTransform {
    /// The pixel of a world point (may lie outside the picture).
    pub fn pixel(&self, x: f32, y: f32) -> (f32, f32) {
        (
            (x - self.lo_x) * self.px_per_m,
            self.height as f32 - (y - self.lo_y) * self.px_per_m,
        )
    }
}

/// The path's colour.
pub(crate) const PATH: Rgb = [20, 20, 200];
/// The start pose's colour.
pub(crate) const START: Rgb = [0, 170, 0];
/// The end pose's colour.
pub(crate) const END: Rgb = [220, 0, 0];
/// The ring around the target's instances.
pub const TARGET_RING: Rgb = [200, 0, 200];
const WALL: Rgb = [60, 60, 60];

/// Pastel tint of a zone.
pub(crate) fn zone_tint(z: Zone) -> Rgb {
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

/// The picture: the map ([`top_down_map`]) with a legend beside it.
/// `px_per_m` is clamped to 4..200.
pub fn top_down(
    world: &World,
    scene: &Scene,
    palette: &Palette,
    overlay: &Overlay,
    px_per_m: f32,
) -> RgbImage {
    let (map, _) = top_down_map(world, scene, palette, overlay, px_per_m);
    let legend = legend(world, palette, overlay);
    let w = map.width() + legend.width();
    let h = map.height().max(legend.height());
    let mut img = RgbImage::from_pixel(w, h, image::Rgb([250, 250, 250]));
    image::imageops::replace(&mut img, &map, 0, 0);
    image::imageops::replace(&mut img, &legend, map.width() as i64, 0);
    img
}

/// The map alone (rooms, labels, walls, objects, target, overlay, scale
/// bar) and where world points land in it.
pub fn top_down_map(
    world: &World,
    scene: &Scene,
    palette: &Palette,
    overlay: &Overlay,
    px_per_m: f32,
) -> (RgbImage, MapTransform) {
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
    // Room under the map for the scale bar.
    lo.y -= 18.0 / scale;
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
    for p in scene.pieces.iter() {
        match p.kind {
            PieceKind::Wall if p.collider => c.obb(&p.footprint, WALL),
            PieceKind::Door(_) | PieceKind::Opening(_) if p.collider => {
                let col = palette.colour(if matches!(p.kind, PieceKind::Door(_)) {
                    "Door"
                } else {
                    "Opening"
                });
                c.obb(&p.footprint, col.unwrap_or(WALL));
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
    // Room labels in each room's top-left corner, clear of most furniture.
    for room in &world.rooms {
        let outline = room.outline();
        if outline.len() < 3 {
            continue;
        }
        let lo = outline
            .iter()
            .fold(Vec2::splat(f32::INFINITY), |a, p| a.min(*p));
        let hi = outline
            .iter()
            .fold(Vec2::splat(f32::NEG_INFINITY), |a, p| a.max(*p));
        let (x, y) = c.pixel(Vec2::new(lo.x, hi.y));
        let (x, y) = (x as i64 + 6, y as i64 + 6);
        text::draw_halo(
            &mut c.img,
            x,
            y,
            room.zone.name(),
            [20, 20, 20],
            [250, 250, 250],
            1,
        );
        let id = format!("({})", room.id);
        text::draw_halo(&mut c.img, x, y + 10, &id, [90, 90, 90], [250, 250, 250], 1);
    }
    for pair in overlay.trajectory.windows(2) {
        c.line(
            Vec2::new(pair[0].0, pair[0].1),
            Vec2::new(pair[1].0, pair[1].1),
            0.04,
            PATH,
        );
    }
    for &(x, y, s) in &overlay.landmarks {
        c.disc(Vec2::new(x, y), 0.12, [0, 0, 0]);
        c.disc(Vec2::new(x, y), 0.09, score_colour(s));
    }
    if let Some(target) = &overlay.target {
        for i in world.instances_of(target) {
            let o = &world.objects[i];
            let p = Vec2::new(o.at[0], o.at[1]);
            let r = (o.size[0].max(o.size[1]) * 0.5 + 0.2).max(0.3);
            c.ring(p, r, 0.06, TARGET_RING);
            let (x, y) = c.pixel(p + Vec2::new(r, r * 0.7));
            let label = format!("target: {}", o.class);
            text::draw_halo(
                &mut c.img,
                x as i64 + 2,
                y as i64 - 8,
                &label,
                TARGET_RING,
                [255, 255, 255],
                1,
            );
        }
    }
    for (pose, col) in [(overlay.start, START), (overlay.end, END)] {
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
    scale_bar(&mut c.img, scale);
    let transform = MapTransform {
        lo_x: c.lo.x,
        lo_y: c.lo.y,
        px_per_m: scale,
        height: h,
    };
    (c.img, transform)
}

/// A bar of a round length (0.5 to 20 m, at most a quarter of the map's
/// width) at the bottom left, labelled with its length.
fn scale_bar(img: &mut RgbImage, px_per_m: f32) {
    let max_px = img.width() as f32 / 4.0;
    let metres = [20.0, 10.0, 5.0, 2.0, 1.0, 0.5]
        .into_iter()
        .find(|m| m * px_per_m <= max_px)
        .unwrap_or(0.5f32);
    let len = (metres * px_per_m).round() as i64;
    let (x, y) = (8i64, img.height() as i64 - 8);
    text::fill_rect(img, x, y - 3, len, 3, [0, 0, 0]);
    text::fill_rect(img, x, y - 7, 2, 7, [0, 0, 0]);
    text::fill_rect(img, x + len - 2, y - 7, 2, 7, [0, 0, 0]);
    let label = if metres < 1.0 {
        format!("{metres} m")
    } else {
        format!("{metres:.0} m")
    };
    text::draw(img, x + len + 6, y - 9, &label, [0, 0, 0], 1);
}

/// The legend panel: map elements, object classes of the world (the
/// target's marked), the overlay's marks and the landmark-score colour bar.
fn legend(world: &World, palette: &Palette, overlay: &Overlay) -> RgbImage {
    #[derive(Clone, Copy)]
    enum Mark {
        Block(Rgb),
        Line(Rgb),
        Disc(Rgb),
        Ring(Rgb),
    }
    let mut entries: Vec<(Mark, String)> = vec![(Mark::Block(WALL), "wall".into())];
    for (class, name) in [("Door", "door"), ("Opening", "opening")] {
        if let Some(col) = palette.colour(class) {
            entries.push((Mark::Block(col), name.into()));
        }
    }
    let mut classes: Vec<&str> = world.objects.iter().map(|o| o.class.as_str()).collect();
    classes.sort_unstable();
    classes.dedup();
    let target = overlay.target.as_deref();
    for class in classes {
        let col = palette.colour(class).unwrap_or([128, 128, 128]);
        let is_target = target.is_some_and(|t| world.counts_as(class, t));
        let name = if is_target {
            format!("{class} (target)")
        } else {
            class.to_string()
        };
        entries.push((Mark::Block(col), name));
    }
    entries.push((Mark::Line(PATH), "path".into()));
    entries.push((Mark::Disc(START), "start".into()));
    entries.push((Mark::Disc(END), "end".into()));
    if let Some(t) = target {
        entries.push((Mark::Ring(TARGET_RING), format!("target ({t})")));
    }
    let row = 14i64;
    let widest = entries
        .iter()
        .map(|(_, n)| text::width(n, 1))
        .max()
        .unwrap_or(0)
        .max(text::width("landmark score", 1));
    let w = (widest as i64 + 44).max(120);
    let h = 28 + row * entries.len() as i64 + 56;
    let mut img = RgbImage::from_pixel(w as u32, h as u32, image::Rgb([250, 250, 250]));
    text::fill_rect(&mut img, 0, 0, 1, h, [200, 200, 200]);
    text::draw(&mut img, 10, 8, "Legend", [0, 0, 0], 1);
    let mut y = 26i64;
    for (mark, name) in &entries {
        let (sx, sy) = (12i64, y + 1);
        match *mark {
            Mark::Block(col) => {
                text::fill_rect(&mut img, sx, sy, 16, 10, col);
                text::stroke_rect(&mut img, sx, sy, 16, 10, 1, [30, 30, 30]);
            }
            Mark::Line(col) => text::fill_rect(&mut img, sx, sy + 4, 16, 3, col),
            Mark::Disc(col) | Mark::Ring(col) => {
                let hollow = matches!(mark, Mark::Ring(_));
                for dy in -5i64..=5 {
                    for dx in -5i64..=5 {
                        let d2 = dx * dx + dy * dy;
                        if d2 <= 25 && (!hollow || d2 >= 10) {
                            text::fill_rect(&mut img, sx + 8 + dx, sy + 5 + dy, 1, 1, col);
                        }
                    }
                }
            }
        }
        text::draw(&mut img, sx + 24, y + 2, name, [20, 20, 20], 1);
        y += row;
    }
    y += 6;
    text::draw(&mut img, 10, y, "landmark score", [0, 0, 0], 1);
    y += 12;
    let bar = (w - 24).max(20);
    for i in 0..bar {
        let col = score_colour(i as f32 / (bar - 1) as f32);
        text::fill_rect(&mut img, 12 + i, y, 1, 10, col);
    }
    text::stroke_rect(&mut img, 11, y - 1, bar + 2, 12, 1, [30, 30, 30]);
    y += 14;
    text::draw(&mut img, 12, y, "0 low", [20, 20, 20], 1);
    let hi = "1 high";
    text::draw(
        &mut img,
        12 + bar - text::width(hi, 1) as i64,
        y,
        hi,
        [20, 20, 20],
        1,
    );
    img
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

    /// The pixel of a world point.
    fn pixel(&self, p: Vec2) -> (f32, f32) {
        (
            (p.x - self.lo.x) * self.scale,
            self.img.height() as f32 - (p.y - self.lo.y) * self.scale,
        )
    }

    fn ring(&mut self, c: Vec2, r: f32, width: f32, col: Rgb) {
        let outer = r + width * 0.5;
        let inner = (r - width * 0.5).max(0.0);
        self.fill(c - Vec2::splat(outer), c + Vec2::splat(outer), col, |p| {
            let d = (p - c).length();
            d <= outer && d >= inner
        });
    }

    fn disc(&mut self, c: Vec2, r: f32, col: Rgb) {
        self.fill(c - Vec2::splat(r), c + Vec2::splat(r), col, |p| {
            (p - c).length() <= r
        });
    }
}
