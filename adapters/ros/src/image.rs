//! `sensor_msgs/Image` <-> [`RgbImage`], with the checks a ROS driver's
//! message must pass before it reaches the detector: a known encoding
//! (`rgb8`, `bgr8`), a non-zero size, `step >= width * 3` and
//! `data.len() >= height * step`. A message that fails is dropped by the
//! node and counted; it never panics.

use crate::msg::{Header, Image};
use geosem_engine::RgbImage;

/// Why an image message was rejected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ImageError {
    #[error("unsupported encoding {0:?} (geosem takes rgb8 or bgr8)")]
    Encoding(String),
    #[error("empty image ({width}x{height})")]
    Empty { width: u32, height: u32 },
    #[error("image too large ({width}x{height}; at most {max} pixels)")]
    TooLarge { width: u32, height: u32, max: u64 },
    #[error("step {step} is shorter than a row of {width} pixels x 3 bytes")]
    Step { step: u32, width: u32 },
    #[error("data has {len} bytes, but height {height} x step {step} needs {needed}")]
    Data {
        len: usize,
        height: u32,
        step: u32,
        needed: u64,
    },
}

/// The largest image accepted: 8192 x 8192.
pub const MAX_PIXELS: u64 = 8192 * 8192;

/// Check a message: encoding, size, step and data length.
pub fn check(msg: &Image) -> Result<(), ImageError> {
    match msg.encoding.as_str() {
        "rgb8" | "bgr8" => {}
        other => return Err(ImageError::Encoding(other.to_string())),
    }
    let (w, h, step) = (msg.width, msg.height, msg.step);
    if w == 0 || h == 0 {
        return Err(ImageError::Empty {
            width: w,
            height: h,
        });
    }
    if (w as u64) * (h as u64) > MAX_PIXELS {
        return Err(ImageError::TooLarge {
            width: w,
            height: h,
            max: MAX_PIXELS,
        });
    }
    let row = w as u64 * 3;
    if (step as u64) < row {
        return Err(ImageError::Step { step, width: w });
    }
    let needed = step as u64 * h as u64;
    if (msg.data.len() as u64) < needed {
        return Err(ImageError::Data {
            len: msg.data.len(),
            height: h,
            step,
            needed,
        });
    }
    Ok(())
}

/// Check a message and convert it to RGB (rows copied; `bgr8` swapped).
pub fn to_rgb(msg: &Image) -> Result<RgbImage, ImageError> {
    check(msg)?;
    let bgr = msg.encoding == "bgr8";
    let (w, h) = (msg.width, msg.height);
    let needed = msg.step as u64 * h as u64;
    let row = w as usize * 3;
    let step = msg.step as usize;
    let mut out = Vec::with_capacity(row * h as usize);
    for y in 0..h as usize {
        let src = &msg.data[y * step..y * step + row];
        if bgr {
            for px in src.chunks_exact(3) {
                out.extend_from_slice(&[px[2], px[1], px[0]]);
            }
        } else {
            out.extend_from_slice(src);
        }
    }
    // The length is exactly w * h * 3 by construction.
    RgbImage::from_raw(w, h, out).ok_or(ImageError::Data {
        len: msg.data.len(),
        height: h,
        step: step as u32,
        needed,
    })
}

/// An `rgb8` message of an image (`step = width * 3`).
pub fn from_rgb(image: &RgbImage, header: Header) -> Image {
    Image {
        header,
        height: image.height(),
        width: image.width(),
        encoding: "rgb8".into(),
        is_bigendian: 0,
        step: image.width() * 3,
        data: image.as_raw().clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn msg(enc: &str, w: u32, h: u32, step: u32, len: usize) -> Image {
        Image {
            encoding: enc.into(),
            width: w,
            height: h,
            step,
            data: (0..len).map(|i| i as u8).collect(),
            ..Default::default()
        }
    }

    #[test]
    fn rgb8_with_padding_round_trips() {
        let m = msg("rgb8", 2, 2, 8, 16);
        let img = to_rgb(&m).unwrap();
        assert_eq!(img.as_raw(), &[0, 1, 2, 3, 4, 5, 8, 9, 10, 11, 12, 13]);
        let back = from_rgb(&img, Header::default());
        assert_eq!(back.step, 6);
        assert_eq!(to_rgb(&back).unwrap(), img);
    }

    #[test]
    fn bgr8_is_swapped() {
        let m = msg("bgr8", 1, 1, 3, 3);
        assert_eq!(to_rgb(&m).unwrap().as_raw(), &[2, 1, 0]);
    }

    #[test]
    fn bad_messages_are_errors() {
        assert!(matches!(
            to_rgb(&msg("mono8", 2, 2, 2, 4)),
            Err(ImageError::Encoding(_))
        ));
        assert!(matches!(
            to_rgb(&msg("rgb8", 0, 2, 0, 0)),
            Err(ImageError::Empty { .. })
        ));
        assert!(matches!(
            to_rgb(&msg("rgb8", 4, 2, 11, 100)),
            Err(ImageError::Step { .. })
        ));
        assert!(matches!(
            to_rgb(&msg("rgb8", 4, 2, 12, 23)),
            Err(ImageError::Data { .. })
        ));
        assert!(matches!(
            to_rgb(&msg("rgb8", u32::MAX, u32::MAX, u32::MAX, 0)),
            Err(ImageError::TooLarge { .. })
        ));
    }
}
