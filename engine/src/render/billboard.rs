//! Particles drawn as sphere impostors: one point sprite per particle that
//! covers its silhouette, a ray-cast sphere with its true depth in the
//! fragment shader (`shaders/billboard.*`).

use glam::{Mat4, Vec3};
use glium::backend::Facade;
use glium::index::{NoIndices, PrimitiveType};
use glium::texture::Texture1d;
use glium::uniforms::{MagnifySamplerFilter, MinifySamplerFilter, SamplerWrapFunction};
use glium::{Blend, Depth, DepthTest, DrawParameters, Program, Surface, VertexBuffer, implement_vertex, uniform};

use glium::framebuffer::SimpleFrameBuffer;

use super::target::linear_program;
use super::{ColorMap, FrameView, Layer, RenderError};

const VERTEX_SHADER: &str = include_str!("../../../shaders/billboard.vert");
const FRAGMENT_SHADER: &str = include_str!("../../../shaders/billboard.frag");

/// The particles of one draw, as plain data.
#[derive(Debug, Clone, Copy)]
pub struct Particles<'a> {
    /// Per particle its centre (x, y, z, world units) and one scalar (w),
    /// coloured through the [`ColorMap`]: the vertex layout as it is, so a
    /// device buffer packed the same way is uploaded without conversion.
    pub points: &'a [[f32; 4]],
    /// The scalars at the map's blue and red ends; values outside are clamped.
    pub value_range: [f32; 2],
    /// Sphere radius, world units, > 0.
    pub radius: f32,
}

/// Ambient + diffuse lighting from one directional light fixed to the camera.
/// A pixel's colour is `map colour * (ambient + diffuse * max(n . l, 0))`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lighting {
    /// Towards the light, in view space (+Z points at the viewer); normalised on use.
    pub direction: Vec3,
    pub ambient: f32,
    pub diffuse: f32,
}

impl Default for Lighting {
    /// A light above, right of and behind the viewer.
    fn default() -> Self {
        Self { direction: Vec3::new(0.3, 0.5, 1.0), ambient: 0.25, diffuse: 0.75 }
    }
}

/// One point of [`Particles::points`], as the vertex shader reads it.
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct ParticleVertex {
    position: [f32; 3],
    value: f32,
}
implement_vertex!(ParticleVertex, position, value);

/// Draws [`Particles`] as lit spheres; keeps the shaders, the colour map
/// texture and the uploaded particles.
pub struct BillboardRenderer {
    program: Program,
    color_map: Texture1d,
    lighting: Lighting,
    vertices: Option<VertexBuffer<ParticleVertex>>,
    value_range: [f32; 2],
    radius: f32,
    tint: Vec3,
    opacity: f32,
}

impl BillboardRenderer {
    /// Builds the shaders and the colour map texture.
    pub fn new(facade: &(impl Facade + ?Sized), lighting: Lighting) -> Result<Self, RenderError> {
        Ok(Self {
            program: linear_program(facade, VERTEX_SHADER, FRAGMENT_SHADER)?,
            color_map: ColorMap.texture(facade)?,
            lighting,
            vertices: None,
            value_range: [0.0, 1.0],
            radius: 1.0,
            tint: Vec3::ONE,
            opacity: 1.0,
        })
    }

    /// Multiplies every mapped colour by `tint` from now on (default white):
    /// walls, for one, are a mid-range value (white on the map) under a grey tint.
    pub fn set_tint(&mut self, tint: Vec3) {
        self.tint = tint;
    }

    /// Draws the spheres this opaque from now on (default 1): below 1 they
    /// are blended over what was drawn before them and hide nothing drawn
    /// after (no depth written), so draw them last. Clamped to 0..1.
    pub fn set_opacity(&mut self, opacity: f32) {
        self.opacity = opacity.clamp(0.0, 1.0);
    }

    /// The lighting it shades with.
    pub fn lighting(&self) -> Lighting {
        self.lighting
    }

    /// Copies the particles to the GPU for the next draws (the buffer is
    /// reused while the count stays the same).
    pub fn upload(&mut self, facade: &(impl Facade + ?Sized), particles: &Particles) -> Result<(), RenderError> {
        if !(particles.radius > 0.0 && particles.radius.is_finite()) {
            return Err(RenderError::InvalidInput(format!("particle radius must be > 0 (got {})", particles.radius)));
        }
        let data: &[ParticleVertex] = bytemuck::cast_slice(particles.points);
        match &mut self.vertices {
            Some(buffer) if buffer.len() == data.len() => buffer.write(data),
            _ => self.vertices = Some(VertexBuffer::dynamic(facade, data)?),
        }
        self.value_range = particles.value_range;
        self.radius = particles.radius;
        Ok(())
    }

    /// Draws the uploaded particles into `surface` (depth-tested, so clear
    /// its depth first) with the given world-to-view and projection matrices.
    pub fn draw(&self, surface: &mut impl Surface, view: Mat4, projection: Mat4) -> Result<(), RenderError> {
        let Some(vertices) = &self.vertices else {
            return Ok(());
        };
        let color_map = self
            .color_map
            .sampled()
            .wrap_function(SamplerWrapFunction::Clamp)
            .magnify_filter(MagnifySamplerFilter::Linear)
            .minify_filter(MinifySamplerFilter::Linear);
        let (width, height) = surface.get_dimensions();
        let uniforms = uniform! {
            view: view.to_cols_array_2d(),
            projection: projection.to_cols_array_2d(),
            viewport: [width as f32, height as f32],
            value_range: self.value_range,
            color_map: color_map,
            tint: self.tint.to_array(),
            radius: self.radius,
            light_direction: self.lighting.direction.normalize_or(Vec3::Z).to_array(),
            ambient: self.lighting.ambient,
            diffuse: self.lighting.diffuse,
            opacity: self.opacity,
        };
        let opaque = self.opacity >= 1.0;
        let parameters = DrawParameters {
            depth: Depth { test: DepthTest::IfLess, write: opaque, ..Depth::default() },
            blend: if opaque { Blend::default() } else { Blend::alpha_blending() },
            ..DrawParameters::default()
        };
        surface.draw(vertices, NoIndices(PrimitiveType::Points), &self.program, &uniforms, &parameters)?;
        Ok(())
    }
}

/// The uploaded particles as a layer of a frame.
impl Layer for BillboardRenderer {
    fn draw(&self, frame: &mut SimpleFrameBuffer<'_>, view: &FrameView) -> Result<(), RenderError> {
        BillboardRenderer::draw(self, frame, view.view, view.projection)
    }
}
