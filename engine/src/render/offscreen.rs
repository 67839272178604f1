//! Everything needed to draw particles without a display: a headless
//! context, an offscreen target and the billboard renderer, in one value.

use std::path::Path;

use glam::Mat4;
use glium::Surface;
use image::RgbaImage;

use super::{BillboardRenderer, HeadlessContext, Lighting, OffscreenTarget, Particles, RenderError};

/// Renders particles into a `width` x `height` image with no window. Owns
/// its GL context, so it stays on the thread that made it.
pub struct OffscreenRenderer {
    // Fields drop in order: the GL objects before the context they live in.
    billboards: BillboardRenderer,
    target: OffscreenTarget,
    context: HeadlessContext,
}

impl OffscreenRenderer {
    /// Makes a headless context, a target and the shaders.
    pub fn new(width: u32, height: u32, lighting: Lighting) -> Result<Self, RenderError> {
        let context = HeadlessContext::new()?;
        let target = OffscreenTarget::new(&context, width, height)?;
        let billboards = BillboardRenderer::new(&context, lighting)?;
        Ok(Self { billboards, target, context })
    }

    /// The GL renderer string (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)").
    pub fn renderer(&self) -> &str {
        self.context.renderer()
    }

    /// The lighting the spheres are shaded with.
    pub fn lighting(&self) -> Lighting {
        self.billboards.lighting()
    }

    /// The target, to read or save what was drawn.
    pub fn target(&self) -> &OffscreenTarget {
        &self.target
    }

    /// Multiplies every mapped colour by `tint` (see [`BillboardRenderer::set_tint`]).
    pub fn set_tint(&mut self, tint: glam::Vec3) {
        self.billboards.set_tint(tint);
    }

    /// Copies particles to the GPU for the next draws.
    pub fn upload(&mut self, particles: &Particles) -> Result<(), RenderError> {
        self.billboards.upload(&self.context, particles)
    }

    /// Clears the target to `background` (linear RGBA) and draws the
    /// uploaded particles with the given camera matrices.
    pub fn draw(&self, view: Mat4, projection: Mat4, background: [f32; 4]) -> Result<(), RenderError> {
        let mut frame = self.target.frame(&self.context)?;
        let [r, g, b, a] = background;
        frame.clear_color_and_depth((r, g, b, a), 1.0);
        self.billboards.draw(&mut frame, view, projection)
    }

    /// Waits for the GL commands issued so far (for timing).
    pub fn finish(&self) {
        self.context.finish();
    }

    /// Writes the image as a PNG file.
    pub fn save_png(&self, path: &Path) -> Result<(), RenderError> {
        self.target.save_png(path)
    }

    /// Reads the image back, top row first.
    pub fn read_rgba(&self) -> RgbaImage {
        self.target.read_rgba()
    }
}
