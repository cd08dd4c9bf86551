//! Preprocessing straight into the model's NCHW `f32` tensor: one bilinear
//! resize pass (OpenCV `INTER_LINEAR` sampling, as YOLOX and Ultralytics
//! train with), channel order and scaling fused in, no intermediate image.
//! Detectors letterbox ([`letterbox_into`]); segmentation models take the
//! image stretched to their input and normalised ([`stretch_into`]).

use crate::RgbImage;

/// How an image becomes the input tensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputSpec {
    /// Tensor width and height.
    pub width: u32,
    pub height: u32,
    /// Channel 0 is blue (YOLOX) instead of red (Ultralytics).
    pub bgr: bool,
    /// Multiplies 0..255 pixel values (1.0 for YOLOX, 1/255 for Ultralytics).
    pub scale: f32,
    /// Grey level of the padding, 0..255 (before `scale`).
    pub pad_value: u8,
    /// Centre the image (Ultralytics) instead of placing it top-left (YOLOX).
    pub centered: bool,
}

/// Where the image went in the tensor: `tensor = image * scale + pad`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Letterbox {
    pub scale: f32,
    pub pad_x: f32,
    pub pad_y: f32,
    /// The resized image's size inside the tensor.
    pub resized_width: u32,
    pub resized_height: u32,
    /// The original image's size.
    pub image_width: u32,
    pub image_height: u32,
}

impl Letterbox {
    /// Computes the placement of a `w`x`h` image in `spec`'s tensor.
    pub fn new(w: u32, h: u32, spec: &InputSpec) -> Letterbox {
        let r = (spec.width as f32 / w as f32).min(spec.height as f32 / h as f32);
        let (rw, rh, px, py) = if spec.centered {
            // Ultralytics: round the size, split the padding, round(d - 0.1).
            let rw = ((w as f32 * r).round() as u32).clamp(1, spec.width);
            let rh = ((h as f32 * r).round() as u32).clamp(1, spec.height);
            let dw = (spec.width - rw) as f32 / 2.0;
            let dh = (spec.height - rh) as f32 / 2.0;
            (
                rw,
                rh,
                (dw - 0.1).round().max(0.0),
                (dh - 0.1).round().max(0.0),
            )
        } else {
            // YOLOX: truncate the size, pad bottom and right.
            let rw = ((w as f32 * r) as u32).clamp(1, spec.width);
            let rh = ((h as f32 * r) as u32).clamp(1, spec.height);
            (rw, rh, 0.0, 0.0)
        };
        Letterbox {
            scale: r,
            pad_x: px,
            pad_y: py,
            resized_width: rw,
            resized_height: rh,
            image_width: w,
            image_height: h,
        }
    }

    /// From tensor pixels back to image pixels, clamped to the image.
    pub fn to_image(&self, x: f32, y: f32) -> (f32, f32) {
        let ix = ((x - self.pad_x) / self.scale).clamp(0.0, self.image_width as f32);
        let iy = ((y - self.pad_y) / self.scale).clamp(0.0, self.image_height as f32);
        (ix, iy)
    }
}

/// One axis of the resize: for every destination index, the two source
/// indices (already multiplied by `stride`) and the weight of the second.
fn axis_taps(dst: u32, src: u32, stride: usize) -> Vec<(usize, usize, f32)> {
    let ratio = src as f32 / dst as f32;
    let last = src as usize - 1;
    (0..dst)
        .map(|d| {
            let f = ((d as f32 + 0.5) * ratio - 0.5).max(0.0);
            let i0 = (f.floor() as usize).min(last);
            let i1 = (i0 + 1).min(last);
            let w = if i0 == last { 0.0 } else { f - i0 as f32 };
            (i0 * stride, i1 * stride, w)
        })
        .collect()
}

/// Letterboxes `image` into `tensor` (`3 * spec.height * spec.width`
/// values, NCHW planes). `None` when the image is empty or the tensor has
/// the wrong length.
pub(crate) fn letterbox_into(
    image: &RgbImage,
    spec: &InputSpec,
    tensor: &mut [f32],
) -> Option<Letterbox> {
    let (w, h) = image.dimensions();
    let (tw, th) = (spec.width as usize, spec.height as usize);
    let plane = tw * th;
    if w == 0 || h == 0 || plane == 0 || tensor.len() != 3 * plane {
        return None;
    }
    let lb = Letterbox::new(w, h, spec);
    tensor.fill(spec.pad_value as f32 * spec.scale);

    let src = image.as_raw().as_slice();
    let row_bytes = w as usize * 3;
    let xs = axis_taps(lb.resized_width, w, 3);
    let ys = axis_taps(lb.resized_height, h, row_bytes);
    let (px, py) = (lb.pad_x as usize, lb.pad_y as usize);
    // Plane order: the tensor's channel c takes the image's channel order[c].
    let order: [usize; 3] = if spec.bgr { [2, 1, 0] } else { [0, 1, 2] };
    let (p0, rest) = tensor.split_at_mut(plane);
    let (p1, p2) = rest.split_at_mut(plane);
    let s = spec.scale;
    let same_size = lb.resized_width == w && lb.resized_height == h;

    for (dy, &(r0, r1, wy)) in ys.iter().enumerate() {
        let base = (py + dy) * tw + px;
        let o0 = &mut p0[base..base + xs.len()];
        let o1 = &mut p1[base..base + xs.len()];
        let o2 = &mut p2[base..base + xs.len()];
        if same_size {
            let row = &src[r0..r0 + row_bytes];
            for (dx, px) in row.chunks_exact(3).enumerate() {
                o0[dx] = px[order[0]] as f32 * s;
                o1[dx] = px[order[1]] as f32 * s;
                o2[dx] = px[order[2]] as f32 * s;
            }
            continue;
        }
        let top = &src[r0..r0 + row_bytes];
        let bot = &src[r1..r1 + row_bytes];
        let wy0 = (1.0 - wy) * s;
        let wy1 = wy * s;
        for (dx, &(c0, c1, wx)) in xs.iter().enumerate() {
            let wx0 = 1.0 - wx;
            let mut v = [0f32; 3];
            for (ch, out) in v.iter_mut().enumerate() {
                let t = top[c0 + ch] as f32 * wx0 + top[c1 + ch] as f32 * wx;
                let b = bot[c0 + ch] as f32 * wx0 + bot[c1 + ch] as f32 * wx;
                *out = t * wy0 + b * wy1;
            }
            o0[dx] = v[order[0]];
            o1[dx] = v[order[1]];
            o2[dx] = v[order[2]];
        }
    }
    Some(lb)
}

/// How an image becomes a segmentation model's input: stretched to
/// `width` x `height` (no letterbox: ADE20K-style models are run on the
/// image resized to their input, so label map column and image column
/// stay proportional), each value `(pixel * scale - mean) / std`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StretchSpec {
    pub width: u32,
    pub height: u32,
    /// Channel 0 is blue instead of red.
    pub bgr: bool,
    /// Multiplies 0..255 pixel values before `mean` is taken off.
    pub scale: f32,
    /// Per image channel R, G, B, whatever order the tensor takes them in.
    pub mean: [f32; 3],
    pub std: [f32; 3],
}

/// Stretches `image` into `tensor` (`3 * spec.height * spec.width` values,
/// NCHW planes), normalised. `None` when the image is empty, the tensor has
/// the wrong length or a `std` is zero or not finite.
pub(crate) fn stretch_into(image: &RgbImage, spec: &StretchSpec, tensor: &mut [f32]) -> Option<()> {
    let (w, h) = image.dimensions();
    let (tw, th) = (spec.width as usize, spec.height as usize);
    let plane = tw * th;
    if w == 0 || h == 0 || plane == 0 || tensor.len() != 3 * plane {
        return None;
    }
    if spec.std.iter().any(|s| !s.is_finite() || *s == 0.0) {
        return None;
    }
    // value = pixel * gain + offset, per image channel.
    let gain = [0, 1, 2].map(|c| spec.scale / spec.std[c]);
    let offset = [0, 1, 2].map(|c| -spec.mean[c] / spec.std[c]);
    let order: [usize; 3] = if spec.bgr { [2, 1, 0] } else { [0, 1, 2] };
    let src = image.as_raw().as_slice();
    let row_bytes = w as usize * 3;
    let xs = axis_taps(spec.width, w, 3);
    let ys = axis_taps(spec.height, h, row_bytes);
    for (dy, &(r0, r1, wy)) in ys.iter().enumerate() {
        let top = &src[r0..r0 + row_bytes];
        let bot = &src[r1..r1 + row_bytes];
        for (dx, &(c0, c1, wx)) in xs.iter().enumerate() {
            for (plane_index, &ch) in order.iter().enumerate() {
                let t = top[c0 + ch] as f32 * (1.0 - wx) + top[c1 + ch] as f32 * wx;
                let b = bot[c0 + ch] as f32 * (1.0 - wx) + bot[c1 + ch] as f32 * wx;
                let v = t * (1.0 - wy) + b * wy;
                tensor[plane_index * plane + dy * tw + dx] = v * gain[ch] + offset[ch];
            }
        }
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(width: u32, height: u32, bgr: bool, centered: bool) -> InputSpec {
        InputSpec {
            width,
            height,
            bgr,
            scale: 1.0,
            pad_value: 114,
            centered,
        }
    }

    #[test]
    fn yolox_letterbox_pads_bottom_right() {
        let img = RgbImage::from_fn(8, 4, |x, y| image::Rgb([x as u8 * 10, y as u8 * 10, 200]));
        let s = spec(8, 8, true, false);
        let mut t = vec![0.0; 3 * 64];
        let lb = letterbox_into(&img, &s, &mut t).unwrap();
        assert_eq!(
            (
                lb.scale,
                lb.pad_x,
                lb.pad_y,
                lb.resized_width,
                lb.resized_height
            ),
            (1.0, 0.0, 0.0, 8, 4)
        );
        // BGR: channel 0 is blue.
        assert_eq!(t[0], 200.0);
        assert_eq!(t[64 + 8 * 2 + 3], 20.0); // green at (3,2) = y*10
        assert_eq!(t[2 * 64 + 8 + 5], 50.0); // red at (5,1) = x*10
        assert_eq!(t[8 * 4], 114.0); // row 4: padding
        assert_eq!(lb.to_image(4.0, 2.0), (4.0, 2.0));
    }

    #[test]
    fn ultralytics_letterbox_centres_and_scales() {
        let img = RgbImage::from_pixel(128, 96, image::Rgb([255, 0, 0]));
        let mut s = spec(64, 64, false, true);
        s.scale = 1.0 / 255.0;
        let mut t = vec![0.0; 3 * 64 * 64];
        let lb = letterbox_into(&img, &s, &mut t).unwrap();
        assert_eq!(
            (
                lb.scale,
                lb.pad_x,
                lb.pad_y,
                lb.resized_width,
                lb.resized_height
            ),
            (0.5, 0.0, 8.0, 64, 48)
        );
        assert!((t[0] - 114.0 / 255.0).abs() < 1e-6); // top padding
        assert!((t[8 * 64] - 1.0).abs() < 1e-6); // red plane, first image row
        assert_eq!(t[4096 + 8 * 64], 0.0); // green
        assert!((t[56 * 64] - 114.0 / 255.0).abs() < 1e-6); // bottom padding
        assert_eq!(lb.to_image(10.0, 18.0), (20.0, 20.0));
        assert_eq!(lb.to_image(-5.0, 200.0), (0.0, 96.0));
    }

    #[test]
    fn bilinear_downscale_averages() {
        // 2x2 -> 1x1 at the centre is the mean of the four pixels.
        let img = RgbImage::from_fn(2, 2, |x, y| image::Rgb([(x + 2 * y) as u8 * 40, 0, 0]));
        let s = spec(1, 1, false, false);
        let mut t = vec![0.0; 3];
        letterbox_into(&img, &s, &mut t).unwrap();
        assert!(letterbox_into(&RgbImage::new(0, 3), &s, &mut t).is_none());
        assert!(letterbox_into(&img, &s, &mut [0.0; 2]).is_none());
        assert!((t[0] - 60.0).abs() < 1e-4, "{}", t[0]);
    }

    #[test]
    fn stretch_normalises_per_channel_and_keeps_the_columns_proportional() {
        // 4x2 image -> 2x2 tensor: each tensor column averages two image columns.
        let img = RgbImage::from_fn(4, 2, |x, _| image::Rgb([x as u8 * 50, 100, 200]));
        let spec = StretchSpec {
            width: 2,
            height: 2,
            bgr: false,
            scale: 1.0 / 255.0,
            mean: [0.5, 0.0, 0.0],
            std: [0.5, 1.0, 2.0],
        };
        let mut t = vec![0.0; 12];
        stretch_into(&img, &spec, &mut t).unwrap();
        // Red at tensor column 0: the mean of 0 and 50, (25/255 - 0.5) / 0.5.
        assert!((t[0] - (25.0 / 255.0 - 0.5) / 0.5).abs() < 1e-5, "{}", t[0]);
        assert!(
            (t[1] - (125.0 / 255.0 - 0.5) / 0.5).abs() < 1e-5,
            "{}",
            t[1]
        );
        assert!((t[4] - 100.0 / 255.0).abs() < 1e-5, "green: {}", t[4]);
        assert!((t[8] - 200.0 / 255.0 / 2.0).abs() < 1e-5, "blue: {}", t[8]);
        let bgr = StretchSpec { bgr: true, ..spec };
        stretch_into(&img, &bgr, &mut t).unwrap();
        assert!(
            (t[0] - 200.0 / 255.0 / 2.0).abs() < 1e-5,
            "blue first: {}",
            t[0]
        );
        assert!(stretch_into(&RgbImage::new(0, 2), &spec, &mut t).is_none());
        assert!(stretch_into(&img, &spec, &mut [0.0; 3]).is_none());
        let zero = StretchSpec {
            std: [0.0, 1.0, 1.0],
            ..spec
        };
        assert!(stretch_into(&img, &zero, &mut t).is_none());
    }
}
