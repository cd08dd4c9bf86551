//! Text in the pictures (legends, room labels, detection labels): the
//! public-domain 8x8 bitmap font of `font8x8`, drawn proportionally (each
//! glyph as wide as its inked columns) so labels stay short. ASCII only;
//! other characters draw as `?`.

use crate::palette::Rgb;
use geosem_engine::RgbImage;

/// Glyph rows of a character, bit 0 the leftmost pixel.
fn glyph(c: char) -> [u8; 8] {
    let i = if c.is_ascii() && !c.is_ascii_control() {
        c as usize
    } else {
        b'?' as usize
    };
    font8x8::legacy::BASIC_LEGACY[i]
}

/// Columns a glyph occupies, including one column of spacing.
fn advance(c: char) -> u32 {
    if c == ' ' {
        return 4;
    }
    let g = glyph(c);
    let ink = g.iter().fold(0u8, |a, r| a | r);
    if ink == 0 {
        return 4;
    }
    // Leading blank columns are dropped too (see `draw`), so the width is
    // the inked span.
    let first = ink.trailing_zeros();
    let last = 7 - ink.leading_zeros();
    last - first + 2
}

/// Height of a line of text at `scale` in pixels.
pub(crate) fn line_height(scale: u32) -> u32 {
    9 * scale.max(1)
}

/// Width of `text` at `scale` in pixels.
pub(crate) fn width(text: &str, scale: u32) -> u32 {
    text.chars().map(advance).sum::<u32>() * scale.max(1)
}

/// Draws `text` with its top-left corner at `(x, y)`; pixels outside the
/// image are clipped.
pub(crate) fn draw(img: &mut RgbImage, x: i64, y: i64, text: &str, colour: Rgb, scale: u32) {
    let s = scale.max(1) as i64;
    let mut pen = x;
    for c in text.chars() {
        let g = glyph(c);
        let ink = g.iter().fold(0u8, |a, r| a | r);
        let first = if ink == 0 { 0 } else { ink.trailing_zeros() };
        for (row, bits) in g.iter().enumerate() {
            for col in 0..8u32 {
                if bits & (1 << col) == 0 {
                    continue;
                }
                let px = pen + (col as i64 - first as i64) * s;
                let py = y + row as i64 * s;
                for dy in 0..s {
                    for dx in 0..s {
                        put(img, px + dx, py + dy, colour);
                    }
                }
            }
        }
        pen += advance(c) as i64 * s;
    }
}

/// Draws `text` with a one-pixel halo of `halo` around every stroke, so it
/// reads on any background.
pub(crate) fn draw_halo(
    img: &mut RgbImage,
    x: i64,
    y: i64,
    text: &str,
    colour: Rgb,
    halo: Rgb,
    scale: u32,
) {
    for (dx, dy) in [
        (-1, 0),
        (1, 0),
        (0, -1),
        (0, 1),
        (-1, -1),
        (1, 1),
        (-1, 1),
        (1, -1),
    ] {
        draw(img, x + dx, y + dy, text, halo, scale);
    }
    draw(img, x, y, text, colour, scale);
}

/// Draws `text` on a filled box with `pad` pixels around it; returns the
/// box's width and height.
pub(crate) fn draw_boxed(
    img: &mut RgbImage,
    x: i64,
    y: i64,
    text: &str,
    colour: Rgb,
    background: Rgb,
    scale: u32,
) -> (u32, u32) {
    let pad = 2 * scale.max(1) as i64;
    let w = width(text, scale) as i64 + 2 * pad;
    let h = line_height(scale) as i64 + pad;
    fill_rect(img, x, y, w, h, background);
    draw(img, x + pad, y + pad, text, colour, scale);
    (w as u32, h as u32)
}

/// Fills a rectangle, clipped to the image.
pub(crate) fn fill_rect(img: &mut RgbImage, x: i64, y: i64, w: i64, h: i64, colour: Rgb) {
    for yy in y.max(0)..(y + h).min(img.height() as i64) {
        for xx in x.max(0)..(x + w).min(img.width() as i64) {
            img.put_pixel(xx as u32, yy as u32, image::Rgb(colour));
        }
    }
}

/// Outlines a rectangle `t` pixels thick, clipped to the image.
pub(crate) fn stroke_rect(img: &mut RgbImage, x: i64, y: i64, w: i64, h: i64, t: i64, colour: Rgb) {
    fill_rect(img, x, y, w, t, colour);
    fill_rect(img, x, y + h - t, w, t, colour);
    fill_rect(img, x, y, t, h, colour);
    fill_rect(img, x + w - t, y, t, h, colour);
}

fn put(img: &mut RgbImage, x: i64, y: i64, colour: Rgb) {
    if x >= 0 && y >= 0 && (x as u64) < img.width() as u64 && (y as u64) < img.height() as u64 {
        img.put_pixel(x as u32, y as u32, image::Rgb(colour));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inked(img: &RgbImage) -> usize {
        img.pixels().filter(|p| p.0 != [255, 255, 255]).count()
    }

    #[test]
    fn text_leaves_ink_and_is_as_wide_as_measured() {
        let mut img = RgbImage::from_pixel(200, 20, image::Rgb([255, 255, 255]));
        draw(&mut img, 2, 2, "Cup 0.93", [0, 0, 0], 1);
        assert!(inked(&img) > 40, "glyphs drew {} pixels", inked(&img));
        let right = (0..200)
            .rev()
            .find(|&x| (0..20).any(|y| img.get_pixel(x, y).0 != [255, 255, 255]))
            .unwrap();
        assert!(
            right < 2 + width("Cup 0.93", 1),
            "ink at x {right} past the measured width"
        );
        assert!(
            width("W", 1) > width("i", 1),
            "proportional: W wider than i"
        );
    }

    #[test]
    fn text_off_the_picture_is_clipped_not_a_panic() {
        let mut img = RgbImage::from_pixel(10, 10, image::Rgb([255, 255, 255]));
        draw(&mut img, -30, -4, "clipped text ÄÖ\u{1F600}", [0, 0, 0], 3);
        draw(&mut img, 8, 8, "x", [0, 0, 0], 2);
        draw_boxed(&mut img, i64::MIN / 4, 5, "far", [0, 0, 0], [9, 9, 9], 1);
        assert!(inked(&img) > 0);
    }
}
