//! An offscreen render target: a colour texture and a depth buffer, drawn
//! into like a window and read back as an image.

use std::path::Path;

use glium::Program;
use glium::backend::Facade;
use glium::framebuffer::{DepthRenderBuffer, SimpleFrameBuffer};
use glium::program::ProgramCreationInput;
use glium::texture::{DepthFormat, MipmapsOption, RawImage2d, Texture2d, UncompressedFloatFormat};
use image::RgbaImage;

use super::RenderError;

/// A shader program that draws into this target: it is linear RGBA8, so the
/// shaders' values are written unchanged (glium's `outputs_srgb: true`).
pub fn linear_program(
    facade: &(impl Facade + ?Sized),
    vertex_shader: &str,
    fragment_shader: &str,
) -> Result<Program, RenderError> {
    let source = ProgramCreationInput::SourceCode {
        vertex_shader,
        tessellation_control_shader: None,
        tessellation_evaluation_shader: None,
        geometry_shader: None,
        fragment_shader,
        transform_feedback_varyings: None,
        outputs_srgb: true,
        // the sphere sprites size their points (shaders/billboard.vert)
        uses_point_size: true,
    };
    Ok(Program::new(facade, source)?)
}

/// A `width` x `height` RGBA8 colour texture (linear, no sRGB conversion)
/// with a 24-bit depth buffer.
pub struct OffscreenTarget {
    color: Texture2d,
    depth: DepthRenderBuffer,
}

impl OffscreenTarget {
    /// Allocates the target; both sides must be at least 1.
    pub fn new(facade: &(impl Facade + ?Sized), width: u32, height: u32) -> Result<Self, RenderError> {
        if width == 0 || height == 0 {
            return Err(RenderError::InvalidInput(format!("an offscreen target of {width}x{height} pixels")));
        }
        let color = Texture2d::empty_with_format(
            facade,
            UncompressedFloatFormat::U8U8U8U8,
            MipmapsOption::NoMipmap,
            width,
            height,
        )?;
        let depth = DepthRenderBuffer::new(facade, DepthFormat::I24, width, height)?;
        Ok(Self { color, depth })
    }

    /// (width, height) in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.color.width(), self.color.height())
    }

    /// Width over height, for a projection matrix.
    pub fn aspect(&self) -> f32 {
        let (width, height) = self.size();
        width as f32 / height as f32
    }

    /// A framebuffer drawing into this target (clear it first).
    pub fn frame(&self, facade: &(impl Facade + ?Sized)) -> Result<SimpleFrameBuffer<'_>, RenderError> {
        Ok(SimpleFrameBuffer::with_depth_buffer(facade, &self.color, &self.depth)?)
    }

    /// The colour texture as an image, top row first (as PNG stores it).
    pub fn read_rgba(&self) -> RgbaImage {
        let raw: RawImage2d<u8> = self.color.read();
        let row = raw.width as usize * 4;
        // OpenGL's rows run bottom to top.
        let pixels = raw.data.chunks_exact(row).rev().flatten().copied().collect();
        RgbaImage::from_raw(raw.width, raw.height, pixels).expect("glium returns width * height RGBA pixels")
    }

    /// Writes the colour texture as a PNG file.
    pub fn save_png(&self, path: &Path) -> Result<(), RenderError> {
        self.read_rgba().save(path).map_err(|source| RenderError::Image { path: path.to_path_buf(), source })
    }
}
