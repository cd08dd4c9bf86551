//! What a world's robot can ever do, checked when a world is validated: it
//! starts on the floor (inside a room), every object is in some room, and
//! its target is somewhere the camera can see from within the success
//! distance. The checks are conservative: they refuse only worlds that
//! are impossible whatever the robot does, so a hard world still loads.
//!
//! Visibility is geometry alone, no rendering: the camera is a pinhole at
//! `camera.height` over the robot's centre, pitched by `camera.pitch`, with
//! the vertical field of view of [`CameraSpec::vfov`]. The robot's centre
//! comes no nearer to a target than its radius beyond the edge of what the
//! target stands on (the best side to approach from), and no farther than
//! `success_distance`, where it must see the target to count it found. A
//! target on a support higher than the camera is hidden below the line
//! from the camera over the support's edge ("too far back" on a shelf).

use crate::geometry::{point_in_polygon, point_segment_distance, Vec2};
use crate::world::{CameraSpec, World};

/// Distance steps (metres) of the visibility search.
const STEP_M: f32 = 0.02;

/// Why the camera can never see object `index` from where the robot may
/// stand within the success distance; `None` when it may.
pub(crate) fn never_visible(world: &World, index: usize) -> Option<String> {
    let o = world.objects.get(index)?;
    let camera = &world.camera;
    let z0 = world.base_height(index)?;
    let z1 = z0 + o.height;
    let reach = world.success_distance;
    // Half the object's diagonal: its nearest and farthest parts.
    let r_o = 0.5 * (o.size[0].hypot(o.size[1]));
    // How far the robot's centre stays from the object's centre.
    let (gap, support_top) = match floor_support(world, index) {
        Some(s) => {
            let fp = world.objects[s].footprint();
            let local = fp.to_local(Vec2::new(o.at[0], o.at[1]));
            let gap = (fp.half.x - local.x.abs())
                .min(fp.half.y - local.y.abs())
                .max(0.0);
            (gap, (s != index).then_some(z0))
        }
        None => (0.0, None),
    };
    let nearest = gap + world.robot.radius * 0.9;
    if nearest > reach {
        return Some(format!(
            "the robot can come no nearer than {nearest:.2} m (it stands {gap:.2} m in from its support's edge), beyond success_distance {reach} m"
        ));
    }
    let (lo, hi) = view_elevations(camera);
    let mut d = nearest;
    loop {
        if visible_at(camera, d, gap, r_o, z0, z1, support_top, lo, hi) {
            return None;
        }
        if d >= reach {
            break;
        }
        d = (d + STEP_M).min(reach);
    }
    let top_seen = camera.height + reach * hi.tan();
    let floor_seen = camera.height + reach.max(r_o) * lo.tan();
    Some(if z0 > top_seen {
        format!(
            "its base is {z0:.2} m up, above the highest the camera sees within success_distance {reach} m ({top_seen:.2} m, camera {} m high, pitch {}, vertical fov {:.1})",
            camera.height,
            camera.pitch,
            camera.vfov()
        )
    } else if z1 < floor_seen && support_top.is_none() {
        format!(
            "its top is {z1:.2} m up, below what the camera sees from any distance up to success_distance {reach} m"
        )
    } else {
        format!(
            "from no distance up to success_distance {reach} m does it show over the edge of its support or within the camera's view (camera {} m high, pitch {}, vertical fov {:.1})",
            camera.height,
            camera.pitch,
            camera.vfov()
        )
    })
}

/// The elevation angles (radians) of the bottom and top of the view.
fn view_elevations(camera: &CameraSpec) -> (f32, f32) {
    let limit = 89.9_f32.to_radians();
    let p = camera.pitch.to_radians();
    let half = 0.5 * camera.vfov().to_radians();
    ((p - half).max(-limit), (p + half).min(limit))
}

/// Whether some part of the object shows with the robot's centre `d` metres
/// from the object's centre.
#[allow(clippy::too_many_arguments)]
fn visible_at(
    camera: &CameraSpec,
    d: f32,
    gap: f32,
    r_o: f32,
    z0: f32,
    z1: f32,
    support_top: Option<f32>,
    lo: f32,
    hi: f32,
) -> bool {
    let hc = camera.height;
    // The support's edge between the camera and the object.
    let edge = (d - gap).max(1e-3);
    (0..=8).any(|k| {
        let x = (d - r_o + 2.0 * r_o * k as f32 / 8.0).max(1e-3);
        let mut low = z0.max(hc + x * lo.tan());
        if let Some(top) = support_top.filter(|t| *t > hc) {
            // Below the line from the camera over the edge: hidden.
            if x > edge {
                low = low.max(hc + (top - hc) * x / edge);
            }
        }
        let high = z1.min(hc + x * hi.tan());
        high > low
    })
}

/// The floor-standing object under object `index` (itself when it stands on
/// the floor); `None` when it hangs at an elevation (a painting).
fn floor_support(world: &World, index: usize) -> Option<usize> {
    let mut cur = index;
    for _ in 0..=world.objects.len() {
        let o = &world.objects[cur];
        if o.elevation.is_some_and(|e| e > 0.0) {
            return None;
        }
        match &o.on {
            None => return Some(cur),
            Some(id) => cur = world.objects.iter().position(|p| &p.id == id)?,
        }
    }
    None
}

/// Whether a point is inside a room, or within `slack` metres of one's
/// outline.
pub(crate) fn in_some_room(world: &World, p: Vec2, slack: f32) -> bool {
    world.rooms.iter().any(|r| {
        let outline = r.outline();
        point_in_polygon(p, &outline)
            || (0..outline.len()).any(|k| {
                let (a, b) = (outline[k], outline[(k + 1) % outline.len()]);
                point_segment_distance(p, a, b) <= slack
            })
    })
}
