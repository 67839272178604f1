//! Rendering: the [`OpenGLSystem`] (a window or a headless EGL context, and
//! the frame every view draws into, as [`Layer`]s), the sphere-impostor
//! particle renderer, coloured lines, and the text overlay.

mod billboard;
mod color_map;
mod headless;
mod lines;
mod overlay;
mod system;
mod target;
mod window;

use std::path::PathBuf;

pub use billboard::{BillboardRenderer, Lighting, Particles};
pub use color_map::ColorMap;
pub use headless::HeadlessContext;
pub use lines::{LineRenderer, Segment, box_edges, floor_grid};
pub use overlay::{Legend, Overlay, OverlayContent, OverlayLine, Tone, compose};
pub use system::{FrameView, Layer, OpenGLSystem};
pub use target::OffscreenTarget;
pub use window::{AppWindow, WindowSettings};

/// What can go wrong while setting up OpenGL or drawing.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("no EGL device to render on ({0}); install Mesa's EGL (libegl1, libegl-mesa0, libgl1-mesa-dri)")]
    NoEglDevice(String),
    #[error("no EGL device gave an OpenGL 3.3 core context: {0}")]
    NoContext(String),
    #[error("the OpenGL context is unusable: {0}")]
    Incompatible(String),
    #[error("could not create a texture: {0}")]
    Texture(#[from] glium::texture::TextureCreationError),
    #[error("could not create a depth buffer: {0}")]
    DepthBuffer(#[from] glium::framebuffer::RenderBufferCreationError),
    #[error("could not create a framebuffer: {0}")]
    Framebuffer(#[from] glium::framebuffer::ValidationError),
    #[error("could not build the shaders: {0}")]
    Program(#[from] glium::ProgramCreationError),
    #[error("could not create a vertex buffer: {0}")]
    VertexBuffer(#[from] glium::vertex::BufferCreationError),
    #[error("could not draw: {0}")]
    Draw(#[from] glium::DrawError),
    #[error("could not swap buffers: {0}")]
    Swap(#[from] glium::SwapBuffersError),
    #[error("could not open the window: {0}")]
    Window(String),
    #[error("{0}")]
    InvalidInput(String),
    #[error("{path}: {source}")]
    Image { path: PathBuf, source: image::ImageError },
}
