//! The frame's overlay: a panel in the top-left corner with lines of text
//! (statistics, state, errors) and a colour legend, rasterised on the CPU
//! (see [`crate::text`]) whenever it changes and drawn over the frame as one
//! textured quad, so captures hold what the window shows. `shaders/overlay.*`.

use glium::backend::Facade;
use glium::index::{NoIndices, PrimitiveType};
use glium::texture::{RawImage2d, Texture2d};
use glium::uniforms::{MagnifySamplerFilter, MinifySamplerFilter};
use glium::{Blend, DrawParameters, Program, Surface, VertexBuffer, implement_vertex, uniform};
use image::{Rgba, RgbaImage};

use glium::framebuffer::SimpleFrameBuffer;

use super::target::linear_program;
use super::{ColorMap, FrameView, Layer, RenderError};
use crate::text::TextWriter;

const VERTEX_SHADER: &str = include_str!("../../../shaders/overlay.vert");
const FRAGMENT_SHADER: &str = include_str!("../../../shaders/overlay.frag");

/// Text size, pixels per em.
pub const TEXT_PIXELS: f32 = 16.0;
/// Room around the panel's contents and between the panel and the frame's corner, pixels.
pub const PADDING: u32 = 8;
/// The legend's colour bar, pixels.
pub const BAR_SIZE: (u32, u32) = (220, 14);
/// The panel's background: black at this opacity.
const BACKGROUND_ALPHA: u8 = 170;

/// How a line of the overlay reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Tone {
    #[default]
    Normal,
    /// Something the user should notice (paused, a notice).
    Warning,
    /// Something went wrong (an unstable run, a bad edit).
    Error,
}

impl Tone {
    fn color(self) -> [u8; 3] {
        match self {
            Self::Normal => [235, 235, 235],
            Self::Warning => [255, 210, 90],
            Self::Error => [255, 110, 100],
        }
    }
}

/// One line of text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OverlayLine {
    pub text: String,
    pub tone: Tone,
}

impl OverlayLine {
    pub fn new(text: impl Into<String>, tone: Tone) -> Self {
        Self { text: text.into(), tone }
    }
}

/// The [`ColorMap`]'s bar with what its ends and middle mean.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Legend {
    /// What the colour shows, e.g. "speed (m/s)".
    pub title: String,
    /// The values at the bar's left end, middle and right end.
    pub low: String,
    pub middle: String,
    pub high: String,
}

/// Everything the overlay says.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct OverlayContent {
    pub lines: Vec<OverlayLine>,
    pub legend: Option<Legend>,
}

/// The panel as an image, top row first: the lines, then the legend, on a
/// translucent black background. Without a font (`writer` is `None`) only
/// the legend's bar is drawn.
pub fn compose(content: &OverlayContent, writer: Option<&TextWriter>) -> RgbaImage {
    let line_height = writer.map_or(0, |w| w.line_height().ceil() as u32);
    let text_width = |text: &str| writer.map_or(0, |w| w.width(text).ceil() as u32);
    let mut width = content.lines.iter().map(|line| text_width(&line.text)).max().unwrap_or(0);
    let mut height = line_height * content.lines.len() as u32;
    let mut bar_width = BAR_SIZE.0;
    if let Some(legend) = &content.legend {
        let labels = text_width(&legend.low) + text_width(&legend.middle) + text_width(&legend.high) + 2 * PADDING;
        bar_width = bar_width.max(labels).max(text_width(&legend.title));
        width = width.max(bar_width);
        height += if content.lines.is_empty() { 0 } else { PADDING } + 2 * line_height + BAR_SIZE.1;
    }
    let mut image = RgbaImage::from_pixel(width + 2 * PADDING, height + 2 * PADDING, Rgba([0, 0, 0, BACKGROUND_ALPHA]));
    let mut y = PADDING;
    for line in &content.lines {
        if let Some(writer) = writer {
            writer.draw(&mut image, PADDING as f32, y as f32, &line.text, line.tone.color());
        }
        y += line_height;
    }
    if let Some(legend) = &content.legend {
        if !content.lines.is_empty() {
            y += PADDING;
        }
        let text = Tone::Normal.color();
        if let Some(writer) = writer {
            writer.draw(&mut image, PADDING as f32, y as f32, &legend.title, text);
        }
        y += line_height;
        for dx in 0..bar_width {
            let [r, g, b] = ColorMap.rgb(dx as f32 / (bar_width - 1).max(1) as f32).map(|c| (c * 255.0).round() as u8);
            for dy in 0..BAR_SIZE.1 {
                image.put_pixel(PADDING + dx, y + dy, Rgba([r, g, b, 255]));
            }
        }
        y += BAR_SIZE.1;
        if let Some(writer) = writer {
            let right = (PADDING + bar_width) as f32;
            writer.draw(&mut image, PADDING as f32, y as f32, &legend.low, text);
            let middle = PADDING as f32 + 0.5 * (bar_width as f32 - writer.width(&legend.middle));
            writer.draw(&mut image, middle, y as f32, &legend.middle, text);
            writer.draw(&mut image, right - writer.width(&legend.high), y as f32, &legend.high, text);
        }
    }
    image
}

#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Corner {
    corner: [f32; 2],
}
implement_vertex!(Corner, corner);

/// Draws the panel of an [`OverlayContent`] in the frame's top-left corner.
pub struct Overlay {
    program: Program,
    quad: VertexBuffer<Corner>,
    writer: Option<TextWriter>,
    content: Option<OverlayContent>,
    panel: Option<Texture2d>,
}

impl Overlay {
    /// Builds the shaders and finds the font (without one, a notice is
    /// printed once and the text is left out).
    pub fn new(facade: &(impl Facade + ?Sized)) -> Result<Self, RenderError> {
        let corners = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]].map(|corner| Corner { corner });
        let writer = match TextWriter::new(TEXT_PIXELS) {
            Ok(writer) => Some(writer),
            Err(notice) => {
                eprintln!("note: {notice}; the overlay is drawn without text");
                None
            }
        };
        Ok(Self {
            program: linear_program(facade, VERTEX_SHADER, FRAGMENT_SHADER)?,
            quad: VertexBuffer::new(facade, &corners)?,
            writer,
            content: None,
            panel: None,
        })
    }

    /// Whether the overlay's text can be drawn (a font was found).
    pub fn has_text(&self) -> bool {
        self.writer.is_some()
    }

    /// Shows `content` from now on; the panel is rasterised again only when it changed.
    pub fn set(&mut self, facade: &(impl Facade + ?Sized), content: &OverlayContent) -> Result<(), RenderError> {
        if self.content.as_ref() == Some(content) {
            return Ok(());
        }
        self.panel = if content.lines.is_empty() && content.legend.is_none() {
            None
        } else {
            let image = compose(content, self.writer.as_ref());
            let size = image.dimensions();
            Some(Texture2d::new(facade, RawImage2d::from_raw_rgba(image.into_raw(), size))?)
        };
        self.content = Some(content.clone());
        Ok(())
    }

    /// The panel's size in pixels, if anything is shown.
    pub fn panel_size(&self) -> Option<(u32, u32)> {
        self.panel.as_ref().map(|panel| (panel.width(), panel.height()))
    }

    /// Blends the panel over `surface` (a target of `target_size` pixels), pixel for pixel.
    pub fn draw_over(&self, surface: &mut impl Surface, target_size: (u32, u32)) -> Result<(), RenderError> {
        let Some(panel) = &self.panel else { return Ok(()) };
        let uniforms = uniform! {
            panel_origin: [PADDING as f32, PADDING as f32],
            panel_size: [panel.width() as f32, panel.height() as f32],
            target_size: [target_size.0 as f32, target_size.1 as f32],
            panel: panel.sampled().magnify_filter(MagnifySamplerFilter::Nearest).minify_filter(MinifySamplerFilter::Nearest),
        };
        let parameters = DrawParameters { blend: Blend::alpha_blending(), ..DrawParameters::default() };
        surface.draw(&self.quad, NoIndices(PrimitiveType::TriangleFan), &self.program, &uniforms, &parameters)?;
        Ok(())
    }
}

/// The overlay as the last layer of a frame.
impl Layer for Overlay {
    fn draw(&self, frame: &mut SimpleFrameBuffer<'_>, view: &FrameView) -> Result<(), RenderError> {
        self.draw_over(frame, view.size)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn content() -> OverlayContent {
        OverlayContent {
            lines: vec![OverlayLine::new("60 fps", Tone::Normal), OverlayLine::new("unstable", Tone::Error)],
            legend: Some(Legend {
                title: "speed (m/s)".into(),
                low: "0".into(),
                middle: "1.5".into(),
                high: "3".into(),
            }),
        }
    }

    #[test]
    fn the_legend_bar_runs_the_colour_map_left_to_right() {
        let image = compose(&content(), None);
        // without text the bar sits right under the padding
        let y = PADDING + PADDING + 1;
        let at = |x: u32| image.get_pixel(x, y).0;
        assert_eq!(at(PADDING), [0, 0, 255, 255], "blue at the low end");
        assert_eq!(at(PADDING + BAR_SIZE.0 - 1), [255, 0, 0, 255], "red at the high end");
        assert_eq!(image.get_pixel(1, 1).0, [0, 0, 0, BACKGROUND_ALPHA], "translucent background");
    }

    #[test]
    fn text_lines_take_their_tone() {
        let writer = TextWriter::new(TEXT_PIXELS).expect("the setup installs a font");
        let image = compose(&content(), Some(&writer));
        let line = writer.line_height().ceil() as u32;
        let reddish = |y0: u32| {
            (y0..y0 + line).any(|y| {
                (0..image.width()).any(|x| {
                    let [r, g, b, _] = image.get_pixel(x, y).0;
                    r > 200 && g < 150 && b < 150
                })
            })
        };
        assert!(!reddish(PADDING), "the first line is not red");
        assert!(reddish(PADDING + line), "the error line is");
        assert!(image.width() >= BAR_SIZE.0 + 2 * PADDING);
    }
}
