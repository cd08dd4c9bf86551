//! The world turned into solid pieces: every wall segment split around its
//! doors and openings, the door and opening frames (two posts and a lintel),
//! and the objects at their base heights. Physics makes colliders of the
//! pieces that stand on the floor; the renderer and the top-down view draw
//! all of them. Built once per world.

use crate::geometry::{point_segment_distance, Obb, Vec2};
use crate::world::{Gap, World};

/// Width of a door post along the wall, metres.
pub(crate) const POST_WIDTH: f32 = 0.1;
/// Height of a lintel's face, metres.
pub(crate) const LINTEL_HEIGHT: f32 = 0.15;
/// How far a gap's centre may be off a wall's centre line beyond half its thickness.
const GAP_TOLERANCE: f32 = 0.05;

/// What a piece belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PieceKind {
    /// Plain wall (also the wall above a door frame).
    Wall,
    /// A door's frame; the index is into [`World::doors`].
    Door(usize),
    /// An opening's frame; the index is into [`World::openings`].
    Opening(usize),
    /// An object; the index is into [`World::objects`].
    Object(usize),
}

/// A solid box: footprint, vertical extent, what it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    pub footprint: Obb,
    pub z0: f32,
    pub z1: f32,
    pub kind: PieceKind,
    /// Stands on the floor and blocks the robot.
    pub collider: bool,
    /// For messages: `wall outer[2]`, `door d1`, `object chair-1`.
    pub label: String,
}

/// All pieces of a world.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    pub pieces: Vec<Piece>,
}

/// The wall segment a gap lies on: (wall index, segment index, distance of
/// the gap's centre from the segment's start). Every gap must have one.
pub(crate) fn wall_of_gap(world: &World, gap: &Gap) -> Option<(usize, usize, f32)> {
    walls_of_gap(world, gap).next()
}

fn walls_of_gap<'a>(
    world: &'a World,
    gap: &'a Gap,
) -> impl Iterator<Item = (usize, usize, f32)> + 'a {
    let p = Vec2::new(gap.at[0], gap.at[1]);
    world.walls.iter().enumerate().flat_map(move |(wi, w)| {
        w.segments()
            .into_iter()
            .enumerate()
            .filter_map(move |(si, (a, b))| {
                let len = (b - a).length();
                if len <= 0.0 {
                    return None;
                }
                let s = (p - a).dot(b - a) / len;
                let off = point_segment_distance(p, a, b);
                let half = gap.width * 0.5;
                (off <= w.thickness * 0.5 + GAP_TOLERANCE
                    && s - half >= -GAP_TOLERANCE
                    && s + half <= len + GAP_TOLERANCE)
                    .then_some((wi, si, s))
            })
    })
}

impl Scene {
    /// Builds the pieces. Works on unvalidated worlds too (validation uses it):
    /// gaps off any wall are skipped, bad numbers give degenerate pieces.
    pub fn build(world: &World) -> Scene {
        let mut pieces = Vec::new();
        let wall_h = world.wall_height;
        // Gaps per wall segment.
        let mut cuts: Vec<Cut> = Vec::new();
        for (list, is_door) in [(&world.doors, true), (&world.openings, false)] {
            for (gi, g) in list.iter().enumerate() {
                let kind = if is_door {
                    PieceKind::Door(gi)
                } else {
                    PieceKind::Opening(gi)
                };
                let h = g.height.unwrap_or(world.door_height).min(wall_h);
                for (wi, si, s) in walls_of_gap(world, g) {
                    cuts.push(((wi, si), s, g.width, h, kind));
                }
            }
        }
        for (wi, wall) in world.walls.iter().enumerate() {
            let segs = wall.segments();
            let many = segs.len() > 1;
            for (si, (a, b)) in segs.into_iter().enumerate() {
                let len = (b - a).length();
                if len.is_nan() || len <= 1e-6 {
                    continue;
                }
                let dir = (b - a) / len;
                let label = if many {
                    format!("wall {}[{si}]", wall.id)
                } else {
                    format!("wall {}", wall.id)
                };
                let t = wall.thickness;
                // Pieces extend half a thickness past the segment ends so corners close.
                let mut solid = vec![(-t * 0.5, len + t * 0.5)];
                let piece = |s0: f32,
                             s1: f32,
                             thick: f32,
                             z0: f32,
                             z1: f32,
                             kind,
                             collider,
                             label: &str| Piece {
                    footprint: Obb::from_segment(a + dir * s0, a + dir * s1, thick, 0.0),
                    z0,
                    z1,
                    kind,
                    collider,
                    label: label.to_string(),
                };
                for &(_, s, w, h, kind) in cuts.iter().filter(|c| c.0 == (wi, si)) {
                    let (g0, g1) = (s - w * 0.5, s + w * 0.5);
                    let (f0, f1) = (g0 - POST_WIDTH, g1 + POST_WIDTH);
                    solid = subtract(&solid, f0, f1);
                    let frame_label = match kind {
                        PieceKind::Door(i) => format!("door {}", world.doors[i].id),
                        PieceKind::Opening(i) => format!("opening {}", world.openings[i].id),
                        _ => label.clone(),
                    };
                    let top = (h + LINTEL_HEIGHT).min(wall_h);
                    // Posts stand a little proud of the wall so the frame shows.
                    let pt = t + 0.02;
                    pieces.push(piece(f0, g0, pt, 0.0, top, kind, true, &frame_label));
                    pieces.push(piece(g1, f1, pt, 0.0, top, kind, true, &frame_label));
                    pieces.push(piece(g0, g1, pt, h, top, kind, false, &frame_label));
                    if top < wall_h {
                        pieces.push(piece(
                            f0,
                            f1,
                            t,
                            top,
                            wall_h,
                            PieceKind::Wall,
                            false,
                            &label,
                        ));
                    }
                }
                for (s0, s1) in solid {
                    if s1 - s0 > 1e-4 {
                        pieces.push(piece(s0, s1, t, 0.0, wall_h, PieceKind::Wall, true, &label));
                    }
                }
            }
        }
        for (i, o) in world.objects.iter().enumerate() {
            let base = world.base_height(i).unwrap_or(0.0);
            pieces.push(Piece {
                footprint: o.footprint(),
                z0: base,
                z1: base + o.height,
                kind: PieceKind::Object(i),
                collider: world.is_floor_object(i),
                label: format!("object {}", o.id),
            });
        }
        Scene { pieces }
    }

    /// Full-height wall pieces that block (not the wall above doors).
    pub fn walls(&self) -> impl Iterator<Item = &Piece> {
        self.pieces
            .iter()
            .filter(|p| p.kind == PieceKind::Wall && p.collider)
    }

    /// Pieces that block the robot.
    pub fn colliders(&self) -> impl Iterator<Item = &Piece> {
        self.pieces.iter().filter(|p| p.collider)
    }
}

/// A gap on a wall segment: ((wall, segment), centre along the segment,
/// width, lintel height, kind).
type Cut = ((usize, usize), f32, f32, f32, PieceKind);

/// Removes `[c0, c1]` from a set of disjoint intervals.
fn subtract(intervals: &[(f32, f32)], c0: f32, c1: f32) -> Vec<(f32, f32)> {
    let mut out = Vec::with_capacity(intervals.len() + 1);
    for &(a, b) in intervals {
        if c1 <= a || c0 >= b {
            out.push((a, b));
            continue;
        }
        if c0 > a {
            out.push((a, c0));
        }
        if c1 < b {
            out.push((c1, b));
        }
    }
    out
}
