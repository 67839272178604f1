//! The picture every chart is drawn on: a white RGB bitmap of a fixed size,
//! the plot on the left and a legend strip on the right, saved as PNG.

use std::path::Path;

use image::{ImageFormat, RgbImage};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{DrawError, PlotError, font::FAMILY};
use crate::output::write_bytes;

/// The width of every chart in pixels.
pub const WIDTH: u32 = 1024;
/// The height of every chart in pixels.
pub const HEIGHT: u32 = 768;
/// The width of the legend strip at the right edge of every chart.
pub const LEGEND_WIDTH: u32 = 200;

/// The area a chart draws on.
pub(crate) type Area<'b> = DrawingArea<BitMapBackend<'b>, Shift>;

/// How a legend entry shows what it names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Swatch {
    /// A short line (a line series).
    Line,
    /// A filled circle (a marker series).
    Dot,
    /// A line with a ring on it (the Pareto front).
    RingedLine,
    /// A filled square (a kind of cell).
    Square,
}

/// One line of the legend.
pub(crate) struct LegendEntry<'s> {
    pub(crate) name: &'s str,
    pub(crate) colour: RGBColor,
    pub(crate) swatch: Swatch,
}

/// Draws a chart with `draw` (given the plot area and the legend strip) on
/// a white [`WIDTH`] x [`HEIGHT`] bitmap, then `footer` small in the
/// bottom-left corner, and saves it at `path` as PNG.
pub(crate) fn render(
    path: &Path,
    footer: Option<&str>,
    draw: impl FnOnce(&Area, &Area) -> Result<(), DrawError>,
) -> Result<(), PlotError> {
    let mut pixels = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
    let drawn = {
        let root = BitMapBackend::with_buffer(&mut pixels, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE)
            .and_then(|()| {
                let (plot, legend) = root.split_horizontally(WIDTH - LEGEND_WIDTH);
                draw(&plot, &legend)
            })
            .and_then(|()| match footer.filter(|f| !f.is_empty()) {
                Some(footer) => {
                    let style = TextStyle::from((FAMILY, 13).into_font())
                        .color(&RGBColor(110, 110, 110))
                        .pos(Pos::new(HPos::Left, VPos::Bottom));
                    root.draw_text(&fit(&root, footer, &style, WIDTH as i32 - 16)?, &style, (8, HEIGHT as i32 - 4))
                }
                None => Ok(()),
            })
            .and_then(|()| root.present())
    };
    drawn.map_err(|source| PlotError::Draw { path: path.to_path_buf(), source })?;
    let image = RgbImage::from_raw(WIDTH, HEIGHT, pixels).expect("the buffer holds WIDTH x HEIGHT RGB pixels");
    let mut png = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut png, ImageFormat::Png)
        .map_err(|source| PlotError::Encode { path: path.to_path_buf(), source })?;
    // whole or absent, as every output (crate::output::atomic)
    Ok(write_bytes(path, png.get_ref())?)
}

/// Draws `entries` top down in the legend strip, each a swatch and its
/// name, wrapped at spaces onto as many lines as it needs (a single word
/// wider than the strip is cut short with "...").
pub(crate) fn legend(area: &Area, entries: &[LegendEntry]) -> Result<(), DrawError> {
    let style = TextStyle::from((FAMILY, 16).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let text_x = 46;
    let room = LEGEND_WIDTH as i32 - text_x - 8;
    let mut y = 70;
    for entry in entries {
        let colour = entry.colour;
        match entry.swatch {
            Swatch::Line => area.draw(&PathElement::new([(8, y), (38, y)], colour.stroke_width(3)))?,
            Swatch::Dot => area.draw(&Circle::new((23, y), 5, colour.filled()))?,
            Swatch::RingedLine => {
                area.draw(&PathElement::new([(8, y), (38, y)], colour.stroke_width(2)))?;
                area.draw(&Circle::new((23, y), 7, colour.stroke_width(2)))?;
            }
            Swatch::Square => area.draw(&Rectangle::new([(12, y - 8), (34, y + 8)], colour.filled()))?,
        }
        for line in wrap(area, entry.name, &style, room)? {
            area.draw_text(&line, &style, (text_x, y))?;
            y += LEGEND_LINE;
        }
        y += LEGEND_GAP;
    }
    Ok(())
}

/// The height of a legend line and the gap after each entry, pixels.
const LEGEND_LINE: i32 = 19;
const LEGEND_GAP: i32 = 8;

/// `text` in lines of at most `room` pixels in `style`, broken at spaces;
/// a word that does not fit on a line of its own is cut short with "...".
pub(crate) fn wrap(area: &Area, text: &str, style: &TextStyle, room: i32) -> Result<Vec<String>, DrawError> {
    let width = |t: &str| area.estimate_text_size(t, style).map(|(w, _)| w as i32);
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let longer = if line.is_empty() { word.to_string() } else { format!("{line} {word}") };
        if width(&longer)? <= room {
            line = longer;
            continue;
        }
        if !line.is_empty() {
            lines.push(std::mem::take(&mut line));
        }
        line = fit(area, word, style, room)?;
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    Ok(lines)
}

/// `text` as it is, or cut short and ended with "..." so that it is at most
/// `room` pixels wide in `style`.
pub(crate) fn fit(area: &Area, text: &str, style: &TextStyle, room: i32) -> Result<String, DrawError> {
    let width = |t: &str| area.estimate_text_size(t, style).map(|(w, _)| w as i32);
    if width(text)? <= room {
        return Ok(text.to_string());
    }
    let chars: Vec<char> = text.chars().collect();
    for keep in (0..chars.len()).rev() {
        let cut: String = chars[..keep].iter().chain(['.'; 3].iter()).collect();
        if width(&cut)? <= room {
            return Ok(cut);
        }
    }
    Ok(String::new())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::font;
    use crate::plot::test_png::{read_chart, temp_path};

    #[test]
    fn a_long_label_is_wrapped_inside_the_legend_and_the_footer_is_drawn() {
        assert!(font::text_available(), "the setup installs a font (tools/setup.sh): {:?}", font::font_notice());
        let label = "improved, Wendland, neighbour cap / CFL, longer than any label a chart has";
        let path = temp_path("legend_wrap.png");
        let entries = [LegendEntry { name: label, colour: BLUE, swatch: Swatch::Dot }];
        render(&path, Some("a device  |  sph commit 0000000"), |_, strip| legend(strip, &entries)).unwrap();
        let image = read_chart(&path);
        let dark = |x: u32, y: u32| image.get_pixel(x, y).0.iter().all(|&c| c < 120);
        let strip = WIDTH - LEGEND_WIDTH;
        let text_rows: Vec<u32> = (0..HEIGHT).filter(|&y| (strip + 40..WIDTH).any(|x| dark(x, y))).collect();
        let lines = 1 + text_rows.windows(2).filter(|w| w[1] - w[0] > 2).count();
        assert!(lines >= 3, "the label takes {lines} lines");
        assert!((0..HEIGHT).all(|y| (WIDTH - 4..WIDTH).all(|x| !dark(x, y))), "text runs off the right edge");
        let grey = (0..400).any(|x| (HEIGHT - 20..HEIGHT).any(|y| image.get_pixel(x, y).0 != [255, 255, 255]));
        assert!(grey, "no footer at the bottom-left");
    }
}
