//! The look of floors and walls: procedural textures (tiles, wood, carpet;
//! plaster walls with a dark skirting board) and lighting (darker with
//! distance, brighter pools under the lights), so that a free-space
//! estimator cannot succeed by looking for one colour.
//!
//! Everything is a function of the world point a pixel shows, evaluated per
//! pixel when a frame is rendered: nothing is precomputed per world or per
//! simulator (building a [`Surfaces`] costs one pass over the palette).
//!
//! Objects, door and opening frames are never textured: they keep their
//! exact class colour, and no texture may produce a class colour (a
//! [`Surfaces`] guards against it, falling back to the flat colour), so the
//! colour-key detector sees the same pixels of every object, and the same
//! boxes, with or without textures. The renderer's owner buffer, which the
//! ground-truth floor boundary reads, does not change either.

use crate::palette::{Palette, Rgb};

/// What the floor is made of; one per world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum FloorMaterial {
    /// 0.6 m ceramic tiles, each its own tone, with dark grout lines.
    Tiles,
    /// 14 cm planks of staggered lengths, each its own tone, with grain.
    Wood,
    /// Fine-grained noise over a mottled, low-frequency pattern.
    Carpet,
}

impl FloorMaterial {
    pub const ALL: [FloorMaterial; 3] = [
        FloorMaterial::Tiles,
        FloorMaterial::Wood,
        FloorMaterial::Carpet,
    ];

    pub fn name(&self) -> &'static str {
        match self {
            FloorMaterial::Tiles => "tiles",
            FloorMaterial::Wood => "wood",
            FloorMaterial::Carpet => "carpet",
        }
    }

    /// The material of a world, drawn from its name (stable across runs).
    pub fn for_world(name: &str) -> FloorMaterial {
        let h = name.bytes().fold(0x811c_9dc5u32, |h, b| {
            (h ^ b as u32).wrapping_mul(0x0100_0193)
        });
        FloorMaterial::ALL[(h % 3) as usize]
    }
}

/// Per-channel distance within which a textured colour counts as a class
/// colour and is replaced by the flat one.
const GUARD: i32 = 2;

/// Textures and lighting for one world and palette.
#[derive(Debug, Clone)]
pub struct Surfaces {
    pub floor: FloorMaterial,
    /// Class colours (packed `0xRRGGBB`).
    classes: Vec<u32>,
    /// One bit per 16x16x16 colour cell: set when a class colour is within
    /// [`GUARD`] of the cell (a quick reject before the exact check).
    near_class: Vec<u64>,
}

fn cell(r: i32, g: i32, b: i32) -> usize {
    ((r >> 4) * 256 + (g >> 4) * 16 + (b >> 4)) as usize
}

impl Surfaces {
    pub fn new(floor: FloorMaterial, palette: &Palette) -> Surfaces {
        let mut near_class = vec![0u64; 4096 / 64];
        let mut classes = Vec::new();
        for (_, c) in palette.classes() {
            let (r, g, b) = (c[0] as i32, c[1] as i32, c[2] as i32);
            classes.push(((r as u32) << 16) | ((g as u32) << 8) | b as u32);
            for dr in [-GUARD, GUARD] {
                for dg in [-GUARD, GUARD] {
                    for db in [-GUARD, GUARD] {
                        let k = cell(
                            (r + dr).clamp(0, 255),
                            (g + dg).clamp(0, 255),
                            (b + db).clamp(0, 255),
                        );
                        near_class[k / 64] |= 1 << (k % 64);
                    }
                }
            }
        }
        Surfaces {
            floor,
            classes,
            near_class,
        }
    }

    /// The surfaces of a world: its floor material ([`FloorMaterial::for_world`]).
    pub fn for_world(name: &str, palette: &Palette) -> Surfaces {
        Surfaces::new(FloorMaterial::for_world(name), palette)
    }

    /// `base` scaled by `k`, unless that lands near a class colour: then `base`.
    fn finish(&self, base: Rgb, k: f32) -> Rgb {
        let c = [0, 1, 2].map(|i| ((base[i] as f32 * k).clamp(0.0, 255.0) + 0.5) as i32);
        let key = cell(c[0], c[1], c[2]);
        if self.near_class[key / 64] & (1 << (key % 64)) != 0 {
            let hit = self.classes.iter().any(|&p| {
                let q = [(p >> 16) as i32, ((p >> 8) & 255) as i32, (p & 255) as i32];
                (0..3).all(|i| (q[i] - c[i]).abs() <= GUARD)
            });
            if hit {
                return base;
            }
        }
        [c[0] as u8, c[1] as u8, c[2] as u8]
    }

    /// The floor's colour at world point `(x, y)`, seen from `dist` metres.
    pub fn floor_colour(&self, base: Rgb, x: f32, y: f32, dist: f32) -> Rgb {
        let k = match self.floor {
            FloorMaterial::Tiles => {
                const SIZE: f32 = 0.6;
                let (fx, fy) = (x / SIZE, y / SIZE);
                let (i, j) = (ffloor(fx), ffloor(fy));
                let (gx, gy) = (fx - i, fy - j);
                let edge = gx.min(1.0 - gx).min(gy).min(1.0 - gy) * SIZE;
                if edge < 0.012 {
                    0.62
                } else {
                    0.93 + 0.14 * hash(i as i32, j as i32, 1)
                        + 0.05 * (hash((x * 50.0) as i32, (y * 50.0) as i32, 2) - 0.5)
                }
            }
            FloorMaterial::Wood => {
                const WIDTH: f32 = 0.14;
                const LENGTH: f32 = 1.5;
                let j = ffloor(y / WIDTH);
                let along = x + LENGTH * hash(j as i32, 0, 3);
                let i = ffloor(along / LENGTH);
                let tone = hash(i as i32, j as i32, 4);
                let across = y / WIDTH - j;
                let end = along / LENGTH - i;
                if across.min(1.0 - across) * WIDTH < 0.005 || end.min(1.0 - end) * LENGTH < 0.005 {
                    0.66
                } else {
                    let grain = tri(y * 60.0 + 5.0 * tone + 0.8 * tri(x * 1.7 + tone));
                    0.84 + 0.24 * tone + 0.08 * (grain - 0.5)
                }
            }
            FloorMaterial::Carpet => {
                let fine = hash(ffloor(x * 70.0) as i32, ffloor(y * 70.0) as i32, 5);
                0.92 + 0.16 * (fine - 0.5) + 0.14 * (value_noise(x / 0.45, y / 0.45, 6) - 0.5)
            }
        };
        self.finish(base, k * light(x, y, dist))
    }

    /// A wall's colour at `s` metres along it (any coordinate that runs
    /// along the wall) and `z` metres above the floor, seen from `dist`
    /// metres at world point `(x, y)`.
    pub fn wall_colour(&self, base: Rgb, s: f32, z: f32, dist: f32, x: f32, y: f32) -> Rgb {
        let k = if z < 0.08 {
            // The skirting board.
            0.55 + 0.04 * hash(ffloor(s * 40.0) as i32, 0, 7)
        } else {
            let plaster = hash(ffloor(s * 35.0) as i32, ffloor(z * 35.0) as i32, 8);
            let patch = value_noise(s / 0.6, z / 0.6, 9);
            (0.97 + 0.06 * (plaster - 0.5) + 0.08 * (patch - 0.5))
                * (0.9 + 0.04 * z.clamp(0.0, 2.5))
        };
        self.finish(base, k * light(x, y, dist))
    }
}

/// Lighting: falls with distance from the camera (a lamp on the robot and
/// the room's own light), with brighter pools under ceiling lights.
fn light(x: f32, y: f32, dist: f32) -> f32 {
    let falloff = 0.68 + 0.32 / (1.0 + 0.2 * dist.max(0.0));
    let pools = smooth(tri(x / 3.1 + 0.2)) * smooth(tri(y / 2.7 + 0.6));
    falloff * (0.94 + 0.14 * pools)
}

/// `x.floor()` without a libm call (x86-64 without SSE 4.1 has no
/// rounding instruction); exact for |x| < 2^31.
fn ffloor(x: f32) -> f32 {
    let i = x as i32 as f32;
    if i > x {
        i - 1.0
    } else {
        i
    }
}

/// A triangle wave of period 1 in [0, 1].
fn tri(t: f32) -> f32 {
    let f = t - ffloor(t);
    1.0 - 2.0 * (f - 0.5).abs()
}

fn smooth(t: f32) -> f32 {
    t * t * (3.0 - 2.0 * t)
}

/// A hash of a lattice point to [0, 1).
fn hash(i: i32, j: i32, salt: u32) -> f32 {
    let mut h = (i as u32).wrapping_mul(0x8da6_b343)
        ^ (j as u32).wrapping_mul(0xd816_3841)
        ^ salt.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 15;
    h = h.wrapping_mul(0x2c1b_3c6d);
    h ^= h >> 12;
    h = h.wrapping_mul(0x297a_2d39);
    h ^= h >> 15;
    (h >> 8) as f32 / (1u32 << 24) as f32
}

/// Bilinear value noise in [0, 1) at lattice scale 1.
fn value_noise(x: f32, y: f32, salt: u32) -> f32 {
    let (i, j) = (ffloor(x), ffloor(y));
    let (fx, fy) = (smooth(x - i), smooth(y - j));
    let (i, j) = (i as i32, j as i32);
    let a = hash(i, j, salt) + (hash(i + 1, j, salt) - hash(i, j, salt)) * fx;
    let b = hash(i, j + 1, salt) + (hash(i + 1, j + 1, salt) - hash(i, j + 1, salt)) * fx;
    a + (b - a) * fy
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn textures_never_produce_a_class_colour() {
        let palette = Palette::default();
        for m in FloorMaterial::ALL {
            let s = Surfaces::new(m, &palette);
            for k in 0..20_000 {
                let (x, y) = ((k % 200) as f32 * 0.037, (k / 200) as f32 * 0.041);
                for base in [palette.floor, palette.wall, palette.ceiling] {
                    for c in [
                        s.floor_colour(base, x, y, x + y),
                        s.wall_colour(base, x, y * 0.3, x, x, y),
                    ] {
                        assert!(palette.class_of(c).is_none(), "{c:?} is a class colour");
                    }
                }
            }
        }
    }

    #[test]
    fn a_colour_next_to_a_class_colour_falls_back_to_the_flat_one() {
        let palette = Palette::default();
        let s = Surfaces::new(FloorMaterial::Tiles, &palette);
        let (_, cup) = palette.classes()[0].clone();
        let base = cup.map(|c| c / 2);
        assert!(palette.class_of(base).is_none());
        // Twice the half lands within a unit of the class colour.
        assert_eq!(s.finish(base, 2.0), base);
        assert_ne!(s.finish(base, 1.5), base);
    }

    #[test]
    fn floor_materials_vary_over_the_floor() {
        let palette = Palette::default();
        for m in FloorMaterial::ALL {
            let s = Surfaces::new(m, &palette);
            let mut seen = std::collections::HashSet::new();
            for k in 0..400 {
                seen.insert(s.floor_colour(palette.floor, k as f32 * 0.013, k as f32 * 0.029, 2.0));
            }
            assert!(seen.len() > 10, "{}: only {} colours", m.name(), seen.len());
        }
    }
}
