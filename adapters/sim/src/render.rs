//! The RGB ego view: a 2.5D column ray caster with a per-pixel depth test.
//!
//! For each image column a ray leaves the camera in the floor plane; every
//! piece it crosses (walls, door frames, objects) is drawn over its vertical
//! extent: its near face from base to top, and its top surface when the
//! camera looks down on it (its underside when above the camera), each row
//! at its true distance. A per-pixel depth test keeps the nearest surface, so
//! a tall chair hides a cup behind it, a lamp taller than the chair shows
//! above it, and a cup on a table is drawn over the table top. Projection is
//! a pinhole with the camera's height and pitch (pitch tilts rows only: the
//! slight keystone of a pitched camera is ignored).
//!
//! Objects are painted exactly in their class colour (no shading), so the
//! colour-key detector can read them back; walls get two tones by face
//! orientation. With [`Surfaces`] floors and walls are textured and lit
//! (see [`crate::surface`]); without, they are flat. Alongside the image the
//! renderer returns which piece owns each pixel (the simulator's ground
//! truth of visibility, and of the floor: [`Renderer::floor_rows`]).

use crate::geometry::Vec2;
use crate::palette::{shade, Palette, Rgb, WALL_SIDE_SHADE};
use crate::scene::{PieceKind, Scene};
use crate::surface::Surfaces;
use crate::world::CameraSpec;
use geosem_engine::RgbImage;

/// Nearest distance drawn, metres (the camera is never inside a solid piece,
/// but it passes under lintels).
const NEAR: f32 = 0.05;

/// One rendered frame: the image, and for each pixel (row-major) the index
/// of the scene piece drawn there plus one (0: floor or ceiling).
#[derive(Debug, Clone)]
pub struct Frame {
    pub image: RgbImage,
    pub owners: Vec<u32>,
}

impl Frame {
    /// The scene piece drawn at a pixel.
    pub fn owner(&self, x: u32, y: u32) -> Option<usize> {
        let w = self.image.width();
        match self.owners.get((y * w + x) as usize) {
            Some(&o) if o > 0 => Some(o as usize - 1),
            _ => None,
        }
    }

    /// How many pixels each piece owns (indexed by piece).
    pub fn pixel_counts(&self, pieces: usize) -> Vec<u32> {
        let mut n = vec![0u32; pieces];
        for &o in &self.owners {
            if o > 0 {
                if let Some(c) = n.get_mut(o as usize - 1) {
                    *c += 1;
                }
            }
        }
        n
    }
}

/// The camera model and scratch buffers' shape.
#[derive(Debug, Clone)]
pub struct Renderer {
    camera: CameraSpec,
    width: u32,
    height: u32,
    focal: f32,
    /// Per column: tangent of the angle right of the optical axis.
    col_tan: Vec<f32>,
    /// Per row: forward depth at which the row's centre meets the floor
    /// (INFINITY at and above the horizon).
    floor_depth: Vec<f32>,
    /// Per row: tangent of the row centre's elevation (pitch included).
    row_tan: Vec<f32>,
}

impl Renderer {
    pub fn new(camera: &CameraSpec) -> Renderer {
        let [width, height] = camera.image;
        let (width, height) = (width.max(1), height.max(1));
        let focal = camera.focal_px(width);
        let cx = width as f32 * 0.5;
        let col_tan = (0..width).map(|u| (u as f32 + 0.5 - cx) / focal).collect();
        let mut r = Renderer {
            camera: *camera,
            width,
            height,
            focal,
            col_tan,
            floor_depth: Vec::new(),
            row_tan: Vec::new(),
        };
        r.floor_depth = (0..height)
            .map(|v| r.depth_at_row(v as f32 + 0.5, 0.0))
            .collect();
        r.row_tan = (0..height)
            .map(|v| {
                (r.camera.pitch.to_radians()
                    + ((height as f32 * 0.5 - (v as f32 + 0.5)) / focal).atan())
                .tan()
            })
            .collect();
        r
    }

    /// Image row (continuous) of the horizon: rows whose centre is at or
    /// below it show floor where nothing else is drawn.
    pub fn horizon(&self) -> f32 {
        self.row_of(self.camera.height, 1.0)
    }

    /// The ground truth of the floor boundary, from the owner buffer: per
    /// column, the top row of the floor seen from the bottom of the image up
    /// (`height`: no floor in the bottom row; 0: floor up to the top).
    pub fn floor_rows(&self, frame: &Frame) -> Vec<u32> {
        let (w, h) = (self.width as usize, self.height as usize);
        let horizon = self.horizon();
        (0..w)
            .map(|u| {
                let mut v = h;
                while v > 0
                    && frame.owners.get((v - 1) * w + u) == Some(&0)
                    && (v as f32 - 0.5) >= horizon
                {
                    v -= 1;
                }
                v as u32
            })
            .collect()
    }

    pub fn camera(&self) -> &CameraSpec {
        &self.camera
    }

    /// Image row (continuous, 0 at the top edge) of a point `height` metres
    /// above the floor at forward depth `depth` metres.
    pub fn row_of(&self, height: f32, depth: f32) -> f32 {
        let elev = (height - self.camera.height).atan2(depth);
        let a = elev - self.camera.pitch.to_radians();
        // Beyond +-90 degrees off the axis the point is off the image anyway.
        let a = a.clamp(-1.55, 1.55);
        self.height as f32 * 0.5 - self.focal * a.tan()
    }

    /// Forward depth at which the ray through row `y` meets the horizontal
    /// plane at `height` (INFINITY if it never does).
    fn depth_at_row(&self, y: f32, height: f32) -> f32 {
        let elev =
            self.camera.pitch.to_radians() + ((self.height as f32 * 0.5 - y) / self.focal).atan();
        let dz = height - self.camera.height;
        let t = elev.tan();
        if dz * t <= 0.0 || t.abs() < 1e-6 {
            f32::INFINITY
        } else {
            dz / t
        }
    }

    /// Renders the scene from the pose `(x, y, yaw)` (metres, radians).
    /// `colours` holds one colour per scene piece (see [`piece_colours`]);
    /// `surfaces` textures floor and walls (flat when `None`).
    pub fn render(
        &self,
        scene: &Scene,
        colours: &[Rgb],
        palette: &Palette,
        pose: (f32, f32, f32),
        surfaces: Option<&Surfaces>,
    ) -> Frame {
        let (w, h) = (self.width as usize, self.height as usize);
        let origin = Vec2::new(pose.0, pose.1);
        let fwd = Vec2::new(pose.2.cos(), pose.2.sin());
        let left = Vec2::new(-fwd.y, fwd.x);
        let mut depth = vec![f32::INFINITY; w * h];
        let mut owners = vec![0u32; w * h];
        let mut pixels = vec![[0u8; 3]; w * h];
        let horizon = self.row_of(self.camera.height, 1.0);
        for v in 0..h {
            let c = if (v as f32 + 0.5) >= horizon {
                palette.floor
            } else {
                palette.ceiling
            };
            pixels[v * w..(v + 1) * w].fill(c);
        }
        // Full-height walls first: their distance per column culls what is behind.
        let mut wall_t = vec![f32::INFINITY; w];
        let wall_h = scene
            .pieces
            .iter()
            .filter(|p| p.kind == PieceKind::Wall)
            .map(|p| p.z1)
            .fold(0.0, f32::max);
        let is_full =
            |p: &crate::scene::Piece| p.kind == PieceKind::Wall && p.z0 <= 0.0 && p.z1 >= wall_h;
        for pass in 0..2 {
            for (pi, piece) in scene.pieces.iter().enumerate() {
                if is_full(piece) != (pass == 0) {
                    continue;
                }
                let Some((u0, u1)) =
                    self.column_range(&piece.footprint.corners(), origin, fwd, left)
                else {
                    continue;
                };
                let base_colour = colours.get(pi).copied().unwrap_or(palette.wall);
                for (u, &tan) in self.col_tan.iter().enumerate().take(u1).skip(u0) {
                    // Column direction: right of the axis is clockwise.
                    let dir = (fwd - left * tan).normalize();
                    let cos = 1.0 / (1.0 + tan * tan).sqrt();
                    let Some((t_in, t_out)) = piece.footprint.ray(origin, dir) else {
                        continue;
                    };
                    let t_in = t_in.max(NEAR);
                    if t_in > wall_t[u] {
                        continue;
                    }
                    if pass == 0 {
                        wall_t[u] = wall_t[u].min(t_in);
                    }
                    // Two tones by face orientation, like a classic ray caster.
                    let n = piece.footprint.entry_normal(origin, dir, t_in);
                    let colour = if piece.kind == PieceKind::Wall && n.y.abs() > n.x.abs() {
                        shade(base_colour, WALL_SIDE_SHADE)
                    } else {
                        base_colour
                    };
                    let (d_in, d_out) = (t_in * cos, t_out * cos);
                    let id = pi as u32 + 1;
                    let mut put = |v: usize, t: f32| {
                        let k = v * w + u;
                        if t < depth[k] {
                            depth[k] = t;
                            owners[k] = id;
                            pixels[k] = colour;
                        }
                    };
                    // Near face.
                    let (ya, yb) = (self.row_of(piece.z1, d_in), self.row_of(piece.z0, d_in));
                    for v in self.rows(ya, yb) {
                        put(v, t_in);
                    }
                    // Top surface seen from above, underside seen from below.
                    for z in [piece.z1, piece.z0] {
                        let looking_down = z < self.camera.height;
                        if (z == piece.z1) != looking_down {
                            continue;
                        }
                        let (ya, yb) = (self.row_of(z, d_out), self.row_of(z, d_in));
                        let (ya, yb) = if ya <= yb { (ya, yb) } else { (yb, ya) };
                        for v in self.rows(ya, yb) {
                            let t = self.depth_at_row(v as f32 + 0.5, z) / cos;
                            put(v, t.clamp(t_in, t_out));
                        }
                    }
                }
            }
        }
        if let Some(surfaces) = surfaces {
            self.texture(
                scene,
                palette,
                surfaces,
                origin,
                fwd,
                left,
                &depth,
                &owners,
                &mut pixels,
            );
        }
        let mut image = RgbImage::new(self.width, self.height);
        for (dst, src) in image.pixels_mut().zip(pixels.iter()) {
            dst.0 = *src;
        }
        Frame { image, owners }
    }

    /// Textures the floor and the walls in place (objects, frames and the
    /// ceiling keep their colour). `depth` is the ray distance per pixel
    /// along the floor plane, `owners` the owner buffer.
    #[allow(clippy::too_many_arguments)]
    fn texture(
        &self,
        scene: &Scene,
        palette: &Palette,
        surfaces: &Surfaces,
        origin: Vec2,
        fwd: Vec2,
        left: Vec2,
        depth: &[f32],
        owners: &[u32],
        pixels: &mut [Rgb],
    ) {
        let w = self.width as usize;
        let horizon = self.horizon();
        let dirs: Vec<(Vec2, f32)> = self
            .col_tan
            .iter()
            .map(|&tan| ((fwd - left * tan).normalize(), (1.0 + tan * tan).sqrt()))
            .collect();
        for (v, (&floor_d, &row_tan)) in self.floor_depth.iter().zip(&self.row_tan).enumerate() {
            let is_floor_row = (v as f32 + 0.5) >= horizon && floor_d.is_finite();
            for (u, &(dir, sec)) in dirs.iter().enumerate() {
                let k = v * w + u;
                let owner = owners[k];
                if owner == 0 {
                    if is_floor_row {
                        let t = floor_d * sec;
                        let p = origin + dir * t;
                        pixels[k] = surfaces.floor_colour(palette.floor, p.x, p.y, t);
                    }
                    continue;
                }
                let Some(piece) = scene.pieces.get(owner as usize - 1) else {
                    continue;
                };
                if piece.kind != PieceKind::Wall {
                    continue;
                }
                let t = depth[k];
                let p = origin + dir * t;
                let z = self.camera.height + t / sec * row_tan;
                pixels[k] = surfaces.wall_colour(pixels[k], p.x + p.y, z, t, p.x, p.y);
            }
        }
    }

    /// Pixel rows whose centres lie in `[ya, yb)`.
    fn rows(&self, ya: f32, yb: f32) -> std::ops::Range<usize> {
        let h = self.height as f32;
        let a = (ya - 0.5).ceil().clamp(0.0, h) as usize;
        let b = (yb - 0.5).ceil().clamp(0.0, h) as usize;
        a..b.max(a)
    }

    /// Columns a footprint can cover, from its corners' bearings; the whole
    /// image when a corner is beside or behind the camera.
    fn column_range(
        &self,
        corners: &[Vec2; 4],
        origin: Vec2,
        fwd: Vec2,
        left: Vec2,
    ) -> Option<(usize, usize)> {
        let w = self.width as f32;
        let cx = w * 0.5;
        let mut lo = f32::INFINITY;
        let mut hi = f32::NEG_INFINITY;
        let mut all_behind = true;
        for c in corners {
            let d = *c - origin;
            let z = d.dot(fwd);
            if z > 0.0 {
                all_behind = false;
            }
            if z < NEAR {
                lo = f32::NEG_INFINITY;
                hi = f32::INFINITY;
                continue;
            }
            let u = cx - self.focal * d.dot(left) / z;
            lo = lo.min(u);
            hi = hi.max(u);
        }
        if all_behind {
            return None;
        }
        let u0 = (lo.floor() - 1.0).clamp(0.0, w) as usize;
        let u1 = (hi.ceil() + 1.0).clamp(0.0, w) as usize;
        (u0 < u1).then_some((u0, u1))
    }
}

/// The colour of every scene piece: walls in the wall colour, door and
/// opening frames and objects in their class colour. Returns the first
/// object class that has no colour as the error.
pub fn piece_colours(
    scene: &Scene,
    world: &crate::world::World,
    palette: &Palette,
) -> Result<Vec<Rgb>, String> {
    scene
        .pieces
        .iter()
        .map(|p| match p.kind {
            PieceKind::Wall => Ok(palette.wall),
            PieceKind::Door(_) => palette.colour("Door").ok_or_else(|| "Door".to_string()),
            PieceKind::Opening(_) => palette
                .colour("Opening")
                .ok_or_else(|| "Opening".to_string()),
            PieceKind::Object(i) => {
                let class = world.objects.get(i).map(|o| o.class.as_str()).unwrap_or("");
                palette.colour(class).ok_or_else(|| class.to_string())
            }
        })
        .collect()
}
