//! The GeoSem map as `visualization_msgs/MarkerArray`: visited cells (a
//! cube list coloured by landmark score, blue 0 to red 1), detected objects
//! (spheres with a text label) and the path (a line strip). One array
//! replaces the last: it starts with a `DELETEALL`.

use crate::brain::MapView;
use crate::msg::{ColorRGBA, Header, Marker, MarkerArray, Point, Pose, Vector3};

/// Blue (0) to red (1) through green.
pub(crate) fn score_colour(score: f64) -> ColorRGBA {
    let s = if score.is_finite() {
        score.clamp(0.0, 1.0) as f32
    } else {
        0.0
    };
    let (r, g, b) = if s < 0.5 {
        (0.0, s * 2.0, 1.0 - s * 2.0)
    } else {
        ((s - 0.5) * 2.0, 1.0 - (s - 0.5) * 2.0, 0.0)
    };
    ColorRGBA { r, g, b, a: 0.6 }
}

/// The markers of a map in `frame`.
pub(crate) fn map_markers(map: &MapView, frame: &str) -> MarkerArray {
    let header = Header::now(frame);
    let m = if map.cell_size_m > 0.0 {
        map.cell_size_m
    } else {
        0.25
    };
    let base = |ns: &str, id: i32, r#type: i32| Marker {
        header: header.clone(),
        ns: ns.into(),
        id,
        r#type,
        action: Marker::ADD,
        pose: Pose::default(),
        ..Default::default()
    };
    let mut markers = vec![Marker {
        header: header.clone(),
        action: Marker::DELETEALL,
        ..Default::default()
    }];
    if !map.cells.is_empty() {
        let mut cells = base("geosem_cells", 0, Marker::CUBE_LIST);
        cells.scale = Vector3 {
            x: m * 0.9,
            y: m * 0.9,
            z: 0.02,
        };
        cells.color = ColorRGBA {
            r: 1.0,
            g: 1.0,
            b: 1.0,
            a: 0.6,
        };
        for c in &map.cells {
            cells.points.push(Point {
                x: c.x as f64 * m,
                y: c.y as f64 * m,
                z: 0.0,
            });
            cells.colors.push(score_colour(c.score));
        }
        markers.push(cells);
    }
    for (i, o) in map.objects.iter().enumerate() {
        let mut s = base("geosem_objects", i as i32, Marker::SPHERE);
        s.pose.position = Point {
            x: o.x * m,
            y: o.y * m,
            z: 0.15,
        };
        s.scale = Vector3 {
            x: 0.2,
            y: 0.2,
            z: 0.2,
        };
        s.color = ColorRGBA {
            r: 1.0,
            g: 0.8,
            b: 0.0,
            a: 0.9,
        };
        markers.push(s);
        let mut t = base("geosem_labels", i as i32, Marker::TEXT_VIEW_FACING);
        t.pose.position = Point {
            x: o.x * m,
            y: o.y * m,
            z: 0.4,
        };
        t.scale = Vector3 {
            x: 0.0,
            y: 0.0,
            z: 0.15,
        };
        t.color = ColorRGBA {
            r: 1.0,
            g: 1.0,
            b: 1.0,
            a: 1.0,
        };
        t.text = format!("{} {:.2}", o.class, o.confidence);
        markers.push(t);
    }
    if map.path.len() >= 2 {
        let mut p = base("geosem_path", 0, Marker::LINE_STRIP);
        p.scale = Vector3 {
            x: 0.03,
            y: 0.0,
            z: 0.0,
        };
        p.color = ColorRGBA {
            r: 0.1,
            g: 0.9,
            b: 0.2,
            a: 1.0,
        };
        p.points = map
            .path
            .iter()
            .map(|&(x, y)| Point {
                x: x * m,
                y: y * m,
                z: 0.05,
            })
            .collect();
        markers.push(p);
    }
    MarkerArray { markers }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::brain::{MapCell, MapObject};

    #[test]
    fn map_becomes_markers() {
        let map = MapView {
            cell_size_m: 0.5,
            cells: vec![
                MapCell {
                    x: 0,
                    y: 0,
                    score: 0.0,
                },
                MapCell {
                    x: 1,
                    y: 0,
                    score: 1.0,
                },
            ],
            objects: vec![MapObject {
                class: "Table".into(),
                x: 2.0,
                y: 1.0,
                confidence: 0.8,
            }],
            path: vec![(0.0, 0.0), (1.0, 0.0)],
        };
        let a = map_markers(&map, "odom");
        let kinds: Vec<i32> = a.markers.iter().map(|m| m.r#type).collect();
        assert_eq!(a.markers[0].action, Marker::DELETEALL);
        assert_eq!(
            kinds[1..],
            [
                Marker::CUBE_LIST,
                Marker::SPHERE,
                Marker::TEXT_VIEW_FACING,
                Marker::LINE_STRIP
            ]
        );
        assert_eq!(a.markers[1].points[1].x, 0.5);
        assert_eq!(a.markers[1].colors[0], score_colour(0.0));
        assert_eq!(score_colour(1.0).r, 1.0);
        assert_eq!(a.markers[2].pose.position.x, 1.0);
        assert_eq!(a.markers[3].text, "Table 0.80");
        assert_eq!(a.markers[1].header.frame_id, "odom");
    }
}
