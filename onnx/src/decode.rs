//! Decoding raw detector outputs into scored boxes (in input-tensor pixels),
//! and class-wise non-maximum suppression.

use crate::BBox;

/// A decoded box before NMS and class mapping, in input-tensor pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Candidate {
    /// The model's class index.
    pub class: usize,
    pub score: f32,
    pub bbox: BBox,
}

fn from_center(cx: f32, cy: f32, w: f32, h: f32) -> BBox {
    BBox::new(cx - w * 0.5, cy - h * 0.5, cx + w * 0.5, cy + h * 0.5)
}

/// YOLOX strides: the grid cells of an input, in the export's order.
pub(crate) const YOLOX_STRIDES: [u32; 3] = [8, 16, 32];

/// Number of grid cells (rows) a YOLOX model has for a `w`x`h` input.
pub(crate) fn yolox_anchor_count(w: u32, h: u32) -> usize {
    YOLOX_STRIDES
        .iter()
        .map(|s| (w / s) as usize * (h / s) as usize)
        .sum()
}

/// The best class of a row of class scores (first wins on ties).
#[inline]
fn best_class(scores: &[f32]) -> (usize, f32) {
    let mut best = (0, f32::NEG_INFINITY);
    for (i, &s) in scores.iter().enumerate() {
        if s > best.1 {
            best = (i, s);
        }
    }
    best
}

/// YOLOX `[N, 5 + C]` rows. With `grid`, rows are raw (offsets and log sizes
/// per grid cell over strides 8/16/32 for a `w`x`h` input; the caller checked
/// `N == yolox_anchor_count(w, h)`); without, cx, cy, w, h are input pixels.
/// Score = objectness * best class score.
pub(crate) fn decode_yolox(
    out: &[f32],
    classes: usize,
    input: (u32, u32),
    grid: bool,
    threshold: f32,
    found: &mut Vec<Candidate>,
) {
    let cols = 5 + classes;
    let mut rows = out.chunks_exact(cols);
    let mut visit = |row: &[f32], gx: f32, gy: f32, stride: f32| {
        let obj = row[4];
        // Class scores are probabilities: obj bounds the score.
        if obj.is_nan() || obj < threshold {
            return;
        }
        let (class, cls) = best_class(&row[5..]);
        let score = obj * cls;
        if score.is_nan() || score < threshold {
            return;
        }
        let bbox = if grid {
            from_center(
                (row[0] + gx) * stride,
                (row[1] + gy) * stride,
                row[2].exp() * stride,
                row[3].exp() * stride,
            )
        } else {
            from_center(row[0], row[1], row[2], row[3])
        };
        if bbox.area() > 0.0
            && bbox.x0.is_finite()
            && bbox.x1.is_finite()
            && bbox.y0.is_finite()
            && bbox.y1.is_finite()
        {
            found.push(Candidate { class, score, bbox });
        }
    };
    if !grid {
        for row in rows {
            visit(row, 0.0, 0.0, 1.0);
        }
        return;
    }
    let (w, h) = input;
    for s in YOLOX_STRIDES {
        let (gw, gh) = (w / s, h / s);
        for gy in 0..gh {
            for gx in 0..gw {
                match rows.next() {
                    Some(row) => visit(row, gx as f32, gy as f32, s as f32),
                    None => return,
                }
            }
        }
    }
}

/// Ultralytics `[4 + C, N]` (channels first): cx, cy, w, h in input pixels,
/// then C class scores, no objectness. Scans class-major (contiguous reads);
/// `best` is scratch space kept by the caller. A too short `out` yields nothing.
pub(crate) fn decode_ultralytics(
    out: &[f32],
    classes: usize,
    anchors: usize,
    threshold: f32,
    best: &mut Vec<(f32, u32)>,
    found: &mut Vec<Candidate>,
) {
    best.clear();
    if out.len() < (4 + classes) * anchors {
        return; // not a [4 + classes, anchors] tensor
    }
    best.resize(anchors, (f32::NEG_INFINITY, 0));
    for c in 0..classes {
        let row = &out[(4 + c) * anchors..(5 + c) * anchors];
        for (b, &s) in best.iter_mut().zip(row) {
            if s > b.0 {
                *b = (s, c as u32);
            }
        }
    }
    let (cx, rest) = out.split_at(anchors);
    let (cy, rest) = rest.split_at(anchors);
    let (w, rest) = rest.split_at(anchors);
    let h = &rest[..anchors];
    for (n, &(score, class)) in best.iter().enumerate() {
        if score >= threshold {
            let bbox = from_center(cx[n], cy[n], w[n], h[n]);
            if bbox.area() > 0.0
                && bbox.x0.is_finite()
                && bbox.x1.is_finite()
                && bbox.y0.is_finite()
                && bbox.y1.is_finite()
            {
                found.push(Candidate {
                    class: class as usize,
                    score,
                    bbox,
                });
            }
        }
    }
}

/// Greedy non-maximum suppression: best score first; a box is dropped when
/// its IoU with a kept box of the same class (any class if `agnostic`) is
/// above `iou`. Returns at most `max` boxes, best first. Sorting is stable,
/// so equal scores keep the decoder's order.
pub(crate) fn nms(
    mut candidates: Vec<Candidate>,
    iou: f32,
    agnostic: bool,
    max: usize,
) -> Vec<Candidate> {
    candidates.sort_by(|a, b| b.score.total_cmp(&a.score));
    let mut kept: Vec<Candidate> = Vec::new();
    for c in candidates {
        if kept.len() >= max {
            break;
        }
        let suppressed = kept
            .iter()
            .any(|k| (agnostic || k.class == c.class) && k.bbox.iou(&c.bbox) > iou);
        if !suppressed {
            kept.push(c);
        }
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cand(class: usize, score: f32, x0: f32, y0: f32, x1: f32, y1: f32) -> Candidate {
        Candidate {
            class,
            score,
            bbox: BBox::new(x0, y0, x1, y1),
        }
    }

    #[test]
    fn nms_is_class_wise() {
        let a = cand(0, 0.9, 0.0, 0.0, 10.0, 10.0);
        let b = cand(0, 0.8, 1.0, 1.0, 11.0, 11.0); // IoU 0.68 with a
        let c = cand(1, 0.7, 1.0, 1.0, 11.0, 11.0);
        let d = cand(0, 0.6, 20.0, 20.0, 30.0, 30.0);
        assert_eq!(nms(vec![d, b, c, a], 0.45, false, 100), vec![a, c, d]);
        assert_eq!(nms(vec![d, b, c, a], 0.45, true, 100), vec![a, d]);
        assert_eq!(nms(vec![d, b, c, a], 0.7, false, 100), vec![a, b, c, d]);
        assert_eq!(nms(vec![d, b, c, a], 0.45, false, 2), vec![a, c]);
    }

    #[test]
    fn yolox_grid_decode() {
        // 32x32 input: 16 + 4 + 1 cells, one class.
        assert_eq!(yolox_anchor_count(32, 32), 21);
        let mut out = vec![0.0; 21 * 6];
        // stride 16 cell (1, 0) is row 16 + 1 = 17
        let r = &mut out[17 * 6..18 * 6];
        r.copy_from_slice(&[0.5, 0.5, 0.0, (2.0f32).ln(), 0.8, 0.5]);
        let mut found = Vec::new();
        decode_yolox(&out, 1, (32, 32), true, 0.3, &mut found);
        assert_eq!(found.len(), 1);
        let c = found[0];
        assert!((c.score - 0.4).abs() < 1e-6);
        let b = c.bbox;
        assert!(
            (b.x0 - 16.0).abs() < 1e-4 && (b.x1 - 32.0).abs() < 1e-4,
            "{b:?}"
        );
        assert!(
            (b.y0 - -8.0).abs() < 1e-4 && (b.y1 - 24.0).abs() < 1e-4,
            "{b:?}"
        );
    }

    #[test]
    fn short_outputs_yield_nothing() {
        let mut found = Vec::new();
        decode_ultralytics(&[0.5; 10], 2, 3, 0.3, &mut Vec::new(), &mut found);
        decode_yolox(&[0.9; 6], 2, (32, 32), true, 0.3, &mut found);
        assert!(found.is_empty());
    }

    #[test]
    fn decoded_yolox_rows_are_pixels() {
        let out = vec![
            20.0, 10.0, 8.0, 4.0, 0.9, 0.1, 0.8, // class 1, 0.72
            5.0, 5.0, 2.0, 2.0, 0.2, 1.0, 1.0, // objectness under the threshold
        ];
        let mut found = Vec::new();
        decode_yolox(&out, 2, (64, 64), false, 0.3, &mut found);
        assert_eq!(found.len(), 1);
        assert_eq!(
            (found[0].class, found[0].bbox),
            (1, BBox::new(16.0, 8.0, 24.0, 12.0))
        );
        assert!((found[0].score - 0.72).abs() < 1e-6);
    }

    #[test]
    fn ultralytics_decode_picks_best_class() {
        // 2 classes, 3 anchors
        let out = vec![
            10.0, 20.0, 30.0, // cx
            10.0, 20.0, 30.0, // cy
            4.0, 4.0, 4.0, // w
            2.0, 2.0, 2.0, // h
            0.1, 0.9, 0.2, // class 0
            0.5, 0.3, 0.1, // class 1
        ];
        let mut found = Vec::new();
        decode_ultralytics(&out, 2, 3, 0.3, &mut Vec::new(), &mut found);
        assert_eq!(
            found,
            vec![
                cand(1, 0.5, 8.0, 9.0, 12.0, 11.0),
                cand(0, 0.9, 18.0, 19.0, 22.0, 21.0)
            ]
        );
    }
}
