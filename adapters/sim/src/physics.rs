//! Collision with rapier2d, and the discrete lattice the robot moves on.
//!
//! Walls (minus their door and opening gaps), door posts and floor objects
//! are fixed cuboid colliders; the robot is a ball of its radius plus a small
//! [`SKIN`], so a robot exactly touching a wall counts as colliding (that
//! makes borderline cases deterministic on a lattice aligned with the walls).
//!
//! Actuation is discrete and exact: the pose is an integer lattice cell
//! `(i, j)` of side `M` (the step) in the start frame, and a heading index in
//! units of the rotation step. Forward moves one cell along the heading: `M`
//! metres on a cardinal heading, `M * sqrt(2)` on a diagonal one, so the
//! engine can mirror the pose by dead reckoning with no drift. A translation
//! that would touch a collider anywhere along the way does not happen.

use crate::geometry::Vec2;
use crate::scene::Scene;
use rapier2d::prelude::*;

/// Extra radius of the robot in collision tests, metres.
pub(crate) const SKIN: f32 = 0.01;
/// Spacing of the collision samples along a translation, metres (much less
/// than the robot's diameter, so nothing thin is skipped).
const SWEEP_STEP: f32 = 0.02;

/// Static colliders of a world and the robot's shape.
pub(crate) struct Physics {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    robot: SharedShape,
}

impl Physics {
    /// Colliders for every blocking piece of the scene; the collider's user
    /// data is the piece index.
    pub(crate) fn new(scene: &Scene, robot_radius: f32) -> Physics {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        for (i, p) in scene.pieces.iter().enumerate() {
            if !p.collider {
                continue;
            }
            let fp = p.footprint;
            let c = ColliderBuilder::cuboid(fp.half.x.max(1e-4), fp.half.y.max(1e-4))
                .position(Pose::new(fp.center, fp.yaw()))
                .user_data(i as u128)
                .build();
            colliders.insert(c);
        }
        let mut broad_phase = BroadPhaseBvh::new();
        let mut narrow_phase = NarrowPhase::new();
        let mut islands = IslandManager::new();
        // One collision step fills the broad phase's BVH for the scene queries.
        CollisionPipeline::new().step(
            0.0,
            &mut islands,
            &mut broad_phase,
            &mut narrow_phase,
            &mut bodies,
            &mut colliders,
            &(),
            &(),
        );
        Physics {
            bodies,
            colliders,
            broad_phase,
            narrow_phase,
            robot: SharedShape::ball(robot_radius + SKIN),
        }
    }

    fn query(&self) -> QueryPipeline<'_> {
        self.broad_phase.as_query_pipeline(
            self.narrow_phase.query_dispatcher(),
            &self.bodies,
            &self.colliders,
            QueryFilter::default(),
        )
    }

    /// The piece the robot would touch standing at `p`, if any.
    pub(crate) fn collision_at(&self, p: Vec2) -> Option<usize> {
        let q = self.query();
        let hit = q
            .intersect_shape(Pose::from_translation(p), self.robot.as_ref())
            .next()
            .map(|(_, c)| c.user_data as usize);
        hit
    }

    /// The first piece the robot would touch moving in a straight line from
    /// `from` to `to` (the end included, the start not).
    pub(crate) fn sweep(&self, from: Vec2, to: Vec2) -> Option<usize> {
        let d = to - from;
        let n = ((d.length() / SWEEP_STEP).ceil() as usize).max(1);
        (1..=n).find_map(|k| self.collision_at(from + d * (k as f32 / n as f32)))
    }

    /// Distance from `p` to the nearest collider surface (0 inside one;
    /// `f32::INFINITY` in an empty world). The robot overlaps a collider
    /// when this is below its radius.
    pub(crate) fn clearance(&self, p: Vec2) -> f32 {
        let q = self.query();
        match q.project_point(p, f32::MAX, true) {
            Some((_, proj)) if proj.is_inside => 0.0,
            Some((_, proj)) => (proj.point - p).length(),
            None => f32::INFINITY,
        }
    }
}

/// The discrete pose: lattice cell in the start frame and heading index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Lattice {
    pub i: i32,
    pub j: i32,
    /// 0 = start heading, counter-clockwise, `0..headings`.
    pub heading: u8,
    /// 8 for 45 degree steps, 4 for 90.
    pub headings: u8,
}

impl Lattice {
    pub fn new(rotation_step_deg: f32) -> Lattice {
        let headings = if rotation_step_deg >= 90.0 { 4 } else { 8 };
        Lattice {
            i: 0,
            j: 0,
            heading: 0,
            headings,
        }
    }

    /// The cell offset of one forward step on the current heading:
    /// `(1, 0)`, `(1, 1)`, `(0, 1)`, ... in the start frame.
    pub fn forward_delta(&self) -> (i32, i32) {
        let eighth = (self.heading as u32 * 8 / self.headings as u32) % 8;
        geosem_engine::EIGHT[eighth as usize]
    }

    /// Heading angle from the start heading, radians.
    pub fn heading_angle(&self) -> f32 {
        self.heading as f32 * std::f32::consts::TAU / self.headings as f32
    }

    /// The lattice moved by `k` forward steps (negative: backward).
    pub fn moved(&self, k: i32) -> Lattice {
        let (di, dj) = self.forward_delta();
        Lattice {
            i: self.i + di * k,
            j: self.j + dj * k,
            ..*self
        }
    }

    /// The lattice turned by `k` heading steps (positive: left).
    pub fn turned(&self, k: i32) -> Lattice {
        let n = self.headings as i32;
        Lattice {
            heading: (self.heading as i32 + k).rem_euclid(n) as u8,
            ..*self
        }
    }

    /// World position of the cell, given the start pose and the step.
    pub fn position(&self, start: (f32, f32, f32), step: f32) -> Vec2 {
        let (x, y, yaw) = start;
        let (s, c) = yaw.sin_cos();
        let (lx, ly) = (self.i as f32 * step, self.j as f32 * step);
        Vec2::new(x + c * lx - s * ly, y + s * lx + c * ly)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagonal_forward_moves_step_times_sqrt2_on_the_lattice() {
        let mut l = Lattice::new(45.0);
        l = l.turned(1);
        assert_eq!(l.forward_delta(), (1, 1));
        let p = l.moved(1).position((0.0, 0.0, 0.0), 0.25);
        assert!((p.length() - 0.25 * 2f32.sqrt()).abs() < 1e-6);
        let l4 = Lattice::new(90.0).turned(1);
        assert_eq!(l4.forward_delta(), (0, 1));
        assert_eq!(Lattice::new(45.0).turned(-1).heading, 7);
        // Start yaw rotates the lattice.
        let p = Lattice::new(45.0)
            .moved(2)
            .position((1.0, 1.0, std::f32::consts::FRAC_PI_2), 0.25);
        assert!((p - Vec2::new(1.0, 1.5)).length() < 1e-6);
    }
}
