//! Small 2D geometry the renderer, the validator and the top-down view share:
//! oriented boxes (footprints of walls, door posts and objects) with exact ray
//! entry/exit distances, overlap and distance tests. Physics uses rapier2d;
//! this module only keeps the renderer exact and free of allocation.

pub(crate) use rapier2d::math::Vec2;

/// An oriented rectangle: centre, half extents along its own axes, rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obb {
    pub center: Vec2,
    pub half: Vec2,
    /// Unit x axis of the box in world coordinates (cos yaw, sin yaw).
    pub axis: Vec2,
}

impl Obb {
    pub fn new(center: Vec2, half: Vec2, yaw: f32) -> Obb {
        Obb {
            center,
            half,
            axis: Vec2::new(yaw.cos(), yaw.sin()),
        }
    }

    /// The box around a segment `a`-`b`, `thickness` wide, extended by
    /// `extend` at both ends.
    pub fn from_segment(a: Vec2, b: Vec2, thickness: f32, extend: f32) -> Obb {
        let d = b - a;
        let len = d.length().max(1e-6);
        let axis = d / len;
        Obb {
            center: (a + b) * 0.5,
            half: Vec2::new(len * 0.5 + extend, thickness * 0.5),
            axis,
        }
    }

    pub fn yaw(&self) -> f32 {
        self.axis.y.atan2(self.axis.x)
    }

    fn perp(&self) -> Vec2 {
        Vec2::new(-self.axis.y, self.axis.x)
    }

    /// The point in the box's local frame.
    pub fn to_local(&self, p: Vec2) -> Vec2 {
        let d = p - self.center;
        Vec2::new(d.dot(self.axis), d.dot(self.perp()))
    }

    /// Corners, counter-clockwise.
    pub fn corners(&self) -> [Vec2; 4] {
        let u = self.axis * self.half.x;
        let v = self.perp() * self.half.y;
        let c = self.center;
        [c - u - v, c + u - v, c + u + v, c - u + v]
    }

    pub fn contains(&self, p: Vec2) -> bool {
        let l = self.to_local(p);
        l.x.abs() <= self.half.x && l.y.abs() <= self.half.y
    }

    /// Euclidean distance from the point to the box (0 inside).
    pub fn distance_to_point(&self, p: Vec2) -> f32 {
        let l = self.to_local(p);
        let dx = (l.x.abs() - self.half.x).max(0.0);
        let dy = (l.y.abs() - self.half.y).max(0.0);
        (dx * dx + dy * dy).sqrt()
    }

    /// Entry and exit distance of the ray `origin + t * dir` (`dir` unit
    /// length) through the box, with `t_out > max(t_in, 0)`; `None` when the
    /// ray misses or the box is behind. `t_in` is negative when the origin is
    /// inside.
    pub fn ray(&self, origin: Vec2, dir: Vec2) -> Option<(f32, f32)> {
        let o = self.to_local(origin);
        let d = Vec2::new(dir.dot(self.axis), dir.dot(self.perp()));
        let mut t0 = f32::NEG_INFINITY;
        let mut t1 = f32::INFINITY;
        for (oi, di, hi) in [(o.x, d.x, self.half.x), (o.y, d.y, self.half.y)] {
            if di.abs() < 1e-9 {
                if oi.abs() > hi {
                    return None;
                }
            } else {
                let inv = 1.0 / di;
                let (a, b) = ((-hi - oi) * inv, (hi - oi) * inv);
                let (a, b) = if a < b { (a, b) } else { (b, a) };
                t0 = t0.max(a);
                t1 = t1.min(b);
                if t0 > t1 {
                    return None;
                }
            }
        }
        if t1 <= 0.0 {
            None
        } else {
            Some((t0, t1))
        }
    }

    /// The outward normal (world frame, up to sign) of the face the ray
    /// enters through at `t_in`.
    pub fn entry_normal(&self, origin: Vec2, dir: Vec2, t_in: f32) -> Vec2 {
        let l = self.to_local(origin + dir * t_in);
        let fx = (l.x.abs() - self.half.x).abs() / self.half.x.max(1e-6);
        let fy = (l.y.abs() - self.half.y).abs() / self.half.y.max(1e-6);
        if fy < fx {
            self.perp()
        } else {
            self.axis
        }
    }

    /// Whether two boxes overlap with positive area (separating axis test;
    /// touching boxes do not overlap).
    pub fn intersects(&self, other: &Obb) -> bool {
        const EPS: f32 = 1e-4;
        let axes = [self.axis, self.perp(), other.axis, other.perp()];
        let a = self.corners();
        let b = other.corners();
        for ax in axes {
            let (amin, amax) = project(&a, ax);
            let (bmin, bmax) = project(&b, ax);
            if amax <= bmin + EPS || bmax <= amin + EPS {
                return false;
            }
        }
        true
    }

    /// Axis-aligned bounds `(min, max)`.
    pub fn aabb(&self) -> (Vec2, Vec2) {
        let c = self.corners();
        let mut lo = c[0];
        let mut hi = c[0];
        for p in &c[1..] {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        (lo, hi)
    }
}

fn project(pts: &[Vec2; 4], axis: Vec2) -> (f32, f32) {
    let mut lo = f32::INFINITY;
    let mut hi = f32::NEG_INFINITY;
    for p in pts {
        let v = p.dot(axis);
        lo = lo.min(v);
        hi = hi.max(v);
    }
    (lo, hi)
}

/// Even-odd point in polygon.
pub(crate) fn point_in_polygon(p: Vec2, poly: &[Vec2]) -> bool {
    let n = poly.len();
    if n < 3 {
        return false;
    }
    let mut inside = false;
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (poly[i], poly[j]);
        if (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// The signed area of a polygon (shoelace; positive counter-clockwise).
pub(crate) fn polygon_area(poly: &[Vec2]) -> f32 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum::<f32>()
        * 0.5
}

/// Whether two edges of a closed polygon that are not neighbours touch or
/// cross, or two neighbours fold back onto each other (a repeated point, a
/// figure eight, a spike). O(n^2): room outlines are short.
pub(crate) fn polygon_self_touches(poly: &[Vec2]) -> bool {
    let n = poly.len();
    let edge = |i: usize| (poly[i], poly[(i + 1) % n]);
    for i in 0..n {
        let (a, b) = edge(i);
        if (b - a).length() < 1e-6 {
            return true;
        }
        for j in i + 1..n {
            let (c, d) = edge(j);
            let neighbours = j == i + 1 || (i == 0 && j == n - 1);
            if neighbours {
                // Neighbours share one point; they touch elsewhere only
                // when one folds back along the other.
                let shared = if j == i + 1 { b } else { a };
                let (p, q) = if j == i + 1 { (a, d) } else { (b, c) };
                let (u, v) = (p - shared, q - shared);
                if u.perp_dot(v).abs() <= 1e-6 * u.length() * v.length() && u.dot(v) > 0.0 {
                    return true;
                }
            } else if segments_touch(a, b, c, d) {
                return true;
            }
        }
    }
    false
}

/// Whether segments `a`-`b` and `c`-`d` share a point.
fn segments_touch(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let orient = |p: Vec2, q: Vec2, r: Vec2| (q - p).perp_dot(r - p);
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let eps = 1e-6;
    (d1.abs() <= eps && point_segment_distance(a, c, d) <= eps)
        || (d2.abs() <= eps && point_segment_distance(b, c, d) <= eps)
        || (d3.abs() <= eps && point_segment_distance(c, a, b) <= eps)
        || (d4.abs() <= eps && point_segment_distance(d, a, b) <= eps)
}

/// Distance from a point to a segment.
pub(crate) fn point_segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let ab = b - a;
    let len2 = ab.length_squared();
    if len2 <= 0.0 {
        return (p - a).length();
    }
    let t = ((p - a).dot(ab) / len2).clamp(0.0, 1.0);
    (p - (a + ab * t)).length()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_polygon_that_crosses_or_repeats_itself_touches_itself() {
        let v = |p: &[[f32; 2]]| p.iter().map(|q| Vec2::new(q[0], q[1])).collect::<Vec<_>>();
        let square = v(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        assert!(!polygon_self_touches(&square));
        assert!((polygon_area(&square) - 1.0).abs() < 1e-6);
        let l_shape = v(&[[0., 0.], [2., 0.], [2., 1.], [1., 1.], [1., 2.], [0., 2.]]);
        assert!(!polygon_self_touches(&l_shape));
        let bowtie = v(&[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]);
        assert!(polygon_self_touches(&bowtie));
        let repeated = v(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
        assert!(polygon_self_touches(&repeated));
        let spike = v(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
        assert!(polygon_self_touches(&spike));
        // Two rooms' worth of square joined at one corner.
        let pinched = v(&[
            [0., 0.],
            [1., 0.],
            [1., 1.],
            [2., 1.],
            [2., 2.],
            [1., 2.],
            [1., 1.],
            [0., 1.],
        ]);
        assert!(polygon_self_touches(&pinched));
        let flat = v(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]);
        assert!(polygon_area(&flat).abs() < 1e-6);
    }

    #[test]
    fn ray_through_axis_aligned_box_gives_entry_and_exit() {
        let b = Obb::new(Vec2::new(3.0, 0.0), Vec2::new(0.5, 1.0), 0.0);
        let (t0, t1) = b.ray(Vec2::ZERO, Vec2::X).unwrap();
        assert!((t0 - 2.5).abs() < 1e-5 && (t1 - 3.5).abs() < 1e-5);
        assert!(b.ray(Vec2::ZERO, -Vec2::X).is_none());
        assert!(b.ray(Vec2::ZERO, Vec2::Y).is_none());
    }

    #[test]
    fn rotated_boxes_overlap_only_when_they_share_area() {
        let a = Obb::new(Vec2::ZERO, Vec2::new(1.0, 1.0), 0.0);
        let b = Obb::new(Vec2::new(2.0, 0.0), Vec2::new(1.0, 1.0), 0.0);
        assert!(!a.intersects(&b), "touching is not overlapping");
        let c = Obb::new(
            Vec2::new(2.3, 0.0),
            Vec2::new(1.0, 1.0),
            std::f32::consts::FRAC_PI_4,
        );
        assert!(a.intersects(&c));
        assert!((a.distance_to_point(Vec2::new(2.0, 0.0)) - 1.0).abs() < 1e-6);
    }
}
