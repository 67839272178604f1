//! Text drawn into images on the CPU: the app's font (found at run time,
//! see [`app_font`]) and a writer that rasterises lines of it into an RGBA
//! image, for the frame's overlay and for captures.

mod font;

pub use font::{FONT_ENV, FONT_PATHS, FontFile, app_font};

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use image::{Rgba, RgbaImage};

/// Draws text in one font and size into images.
pub struct TextWriter {
    font: FontRef<'static>,
    scale: PxScale,
}

impl TextWriter {
    /// The app's font at `pixels` per em; `Err` is [`app_font`]'s notice.
    pub fn new(pixels: f32) -> Result<Self, &'static str> {
        let file = app_font()?;
        let font = FontRef::try_from_slice(file.bytes).map_err(|_| "the app's font does not parse")?;
        Ok(Self { font, scale: PxScale::from(pixels) })
    }

    /// Height of a line (ascent - descent + line gap), pixels.
    pub fn line_height(&self) -> f32 {
        let font = self.font.as_scaled(self.scale);
        font.height() + font.line_gap()
    }

    /// Width of `text` on one line, pixels.
    pub fn width(&self, text: &str) -> f32 {
        self.layout(text, 0.0).last().map_or(0.0, |&(_, _, end)| end)
    }

    /// Draws `text` with its top-left corner at (x, y), blending `color`
    /// over the image by glyph coverage; parts outside are clipped.
    pub fn draw(&self, image: &mut RgbaImage, x: f32, y: f32, text: &str, color: [u8; 3]) {
        let scaled = self.font.as_scaled(self.scale);
        let baseline = y + scaled.ascent();
        for (glyph_id, pen_x, _) in self.layout(text, x) {
            let glyph = glyph_id.with_scale_and_position(self.scale, point(pen_x, baseline));
            let Some(outline) = self.font.outline_glyph(glyph) else { continue };
            let bounds = outline.px_bounds();
            outline.draw(|gx, gy, coverage| {
                let (px, py) = (bounds.min.x as i64 + gx as i64, bounds.min.y as i64 + gy as i64);
                if px < 0 || py < 0 || px >= image.width() as i64 || py >= image.height() as i64 {
                    return;
                }
                blend(image.get_pixel_mut(px as u32, py as u32), color, coverage.clamp(0.0, 1.0));
            });
        }
    }

    /// Each glyph of `text` with the pen position it starts at, then the
    /// glyph's end: (glyph, x where it starts, x after it).
    fn layout(&self, text: &str, x: f32) -> Vec<(ab_glyph::GlyphId, f32, f32)> {
        let scaled = self.font.as_scaled(self.scale);
        let mut pen = x;
        let mut previous = None;
        text.chars()
            .map(|c| {
                let id = scaled.glyph_id(c);
                if let Some(previous) = previous {
                    pen += scaled.kern(previous, id);
                }
                previous = Some(id);
                let start = pen;
                pen += scaled.h_advance(id);
                (id, start, pen)
            })
            .collect()
    }
}

/// `color` over `pixel` with opacity `alpha`; the result is at least as opaque as either.
fn blend(pixel: &mut Rgba<u8>, color: [u8; 3], alpha: f32) {
    for (channel, &value) in pixel.0.iter_mut().zip(&color) {
        *channel = (*channel as f32 * (1.0 - alpha) + value as f32 * alpha).round() as u8;
    }
    pixel.0[3] = pixel.0[3].max((alpha * 255.0).round() as u8);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_covers_pixels_where_it_is_drawn_and_nowhere_else() {
        let writer = match TextWriter::new(16.0) {
            Ok(writer) => writer,
            // the repository's setup installs a font; say so rather than pass quietly
            Err(notice) => panic!("no font to test with: {notice}"),
        };
        let mut image = RgbaImage::from_pixel(200, 40, Rgba([0, 0, 0, 0]));
        let width = writer.width("fps 60");
        assert!(width > 30.0 && width < 100.0, "width {width}");
        writer.draw(&mut image, 10.0, 5.0, "fps 60", [255, 255, 255]);
        let lit: Vec<(u32, u32)> =
            image.enumerate_pixels().filter(|(_, _, p)| p.0[3] > 128).map(|(x, y, _)| (x, y)).collect();
        assert!(lit.len() > 40, "{} pixels lit", lit.len());
        let (min_x, max_x) = (lit.iter().map(|p| p.0).min().unwrap(), lit.iter().map(|p| p.0).max().unwrap());
        let max_y = lit.iter().map(|p| p.1).max().unwrap();
        assert!(min_x >= 10 && max_x as f32 <= 10.0 + width + 1.0, "x {min_x}..{max_x}");
        assert!(max_y as f32 <= 5.0 + writer.line_height(), "y up to {max_y}");
        // clipped at the image's edge, no panic
        writer.draw(&mut image, 190.0, 30.0, "clipped text", [255, 0, 0]);
    }

    #[test]
    fn blending_mixes_by_coverage() {
        let mut pixel = Rgba([0, 0, 0, 0]);
        blend(&mut pixel, [200, 100, 0], 0.5);
        assert_eq!(pixel, Rgba([100, 50, 0, 128]));
        blend(&mut pixel, [200, 100, 0], 1.0);
        assert_eq!(pixel, Rgba([200, 100, 0, 255]));
    }
}
