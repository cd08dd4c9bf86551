//! The ego view as people read it: the frame scaled up (nearest pixel, so
//! the robot's resolution stays visible), each detection's box with its
//! class name and confidence, the target's boxes in their own colour, and
//! an optional caption (step, action, rule) along the bottom.

use crate::text;
use geosem_engine::{Detection, RgbImage};

/// Box colour of the target class.
pub(crate) const TARGET_BOX: [u8; 3] = [255, 220, 0];
/// Box colour of every other class.
pub(crate) const OTHER_BOX: [u8; 3] = [255, 255, 255];

/// What to draw over one frame.
#[derive(Debug, Clone, Default)]
pub struct Annotation<'a> {
    pub detections: &'a [Detection],
    /// Detections of this class (exact name) get `TARGET_BOX`.
    pub target: Option<&'a str>,
    /// A line of text under the frame.
    pub caption: Option<String>,
}

/// The frame scaled by `scale` (1..=8) with boxes, labels and caption.
pub fn annotate(frame: &RgbImage, a: &Annotation<'_>, scale: u32) -> RgbImage {
    let s = scale.clamp(1, 8);
    let (w, h) = (frame.width() * s, frame.height() * s);
    let caption_h = if a.caption.is_some() {
        text::line_height(1) + 6
    } else {
        0
    };
    let mut img = RgbImage::from_pixel(w, h + caption_h, image::Rgb([20, 20, 20]));
    for (x, y, p) in frame.enumerate_pixels() {
        for dy in 0..s {
            for dx in 0..s {
                img.put_pixel(x * s + dx, y * s + dy, *p);
            }
        }
    }
    let sf = s as f32;
    for d in a.detections {
        let b = &d.bbox;
        if !(b.x0.is_finite() && b.y0.is_finite() && b.x1.is_finite() && b.y1.is_finite()) {
            continue;
        }
        let col = if a.target == Some(d.class.as_str()) {
            TARGET_BOX
        } else {
            OTHER_BOX
        };
        let (x0, y0) = ((b.x0 * sf) as i64, (b.y0 * sf) as i64);
        let (bw, bh) = (
            ((b.x1 - b.x0) * sf).max(2.0) as i64,
            ((b.y1 - b.y0) * sf).max(2.0) as i64,
        );
        // A dark edge outside the coloured one: visible on light and dark.
        text::stroke_rect(&mut img, x0 - 1, y0 - 1, bw + 2, bh + 2, 1, [0, 0, 0]);
        text::stroke_rect(&mut img, x0, y0, bw, bh, 2, col);
        let label = format!("{} {:.2}", d.class, d.confidence);
        let lh = text::line_height(1) as i64 + 2;
        // Above the box, or inside its top when the box touches the top.
        let ly = if y0 - lh >= 0 { y0 - lh } else { y0 + 2 };
        let lw = text::width(&label, 1) as i64 + 4;
        let lx = x0.clamp(0, (w as i64 - lw).max(0));
        text::draw_boxed(&mut img, lx, ly, &label, [0, 0, 0], col, 1);
    }
    if let Some(c) = &a.caption {
        text::draw(&mut img, 4, h as i64 + 3, c, [240, 240, 240], 1);
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;
    use geosem_engine::BBox;

    #[test]
    fn a_detection_gets_its_box_and_label_and_the_target_its_colour() {
        let frame = RgbImage::from_pixel(80, 60, image::Rgb([120, 120, 120]));
        let dets = vec![
            Detection {
                class: "Cup".into(),
                confidence: 0.9,
                bbox: BBox::new(30.0, 30.0, 50.0, 50.0),
            },
            Detection {
                class: "Chair".into(),
                confidence: 0.5,
                bbox: BBox::new(2.0, 2.0, 20.0, 20.0),
            },
        ];
        let a = Annotation {
            detections: &dets,
            target: Some("Cup"),
            caption: Some("step 3 forward".into()),
        };
        let img = annotate(&frame, &a, 2);
        assert_eq!((img.width(), img.height()), (160, 120 + 15));
        // The target's box edge (left side, middle) is yellow, the other's white.
        assert_eq!(img.get_pixel(60, 80).0, TARGET_BOX);
        assert_eq!(img.get_pixel(4, 20).0, OTHER_BOX);
        // Text was drawn in the caption strip.
        assert!((0..160).any(|x| img.get_pixel(x, 126).0 == [240, 240, 240]));
        let plain = annotate(&frame, &Annotation::default(), 2);
        assert_eq!(plain.get_pixel(60, 80).0, [120, 120, 120]);
    }

    #[test]
    fn boxes_outside_the_frame_or_not_finite_are_no_panic() {
        let frame = RgbImage::from_pixel(10, 10, image::Rgb([0, 0, 0]));
        let dets = vec![
            Detection {
                class: "X".into(),
                confidence: 1.0,
                bbox: BBox::new(-50.0, -50.0, 500.0, 1e9),
            },
            Detection {
                class: "Y".into(),
                confidence: f32::NAN,
                bbox: BBox::new(f32::NAN, 0.0, f32::INFINITY, 3.0),
            },
        ];
        let a = Annotation {
            detections: &dets,
            ..Default::default()
        };
        let _ = annotate(&frame, &a, 0);
        let _ = annotate(&frame, &a, 100);
    }
}
