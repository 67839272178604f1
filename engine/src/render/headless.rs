//! A headless OpenGL context: EGL on a device (Mesa's software renderer
//! where there is no GPU), surfaceless, so it needs no display or window.
//!
//! glutin enumerates the EGL devices; the first on which an OpenGL 3.3 core
//! context can be made current wins. The context is wrapped in a small
//! [`glium::backend::Backend`] so glium draws with it. It has no default
//! framebuffer: draw into an [`OffscreenTarget`](super::OffscreenTarget).
//! A context is not `Send`: each thread (each test) makes its own.

use std::ffi::{CString, c_void};
use std::rc::Rc;

use glium::backend::{Backend, Context, Facade};
use glium::debug::DebugCallbackBehavior;
use glutin::api::egl::context::PossiblyCurrentContext;
use glutin::api::egl::device::Device;
use glutin::api::egl::display::Display;
use glutin::config::{ConfigSurfaceTypes, ConfigTemplateBuilder};
use glutin::context::{ContextApi, ContextAttributesBuilder, GlProfile, Version};
use glutin::prelude::*;

use super::RenderError;

/// An OpenGL 3.3+ core context on an EGL device, with no surface. Dropping
/// it frees glium's objects, then the EGL context.
pub struct HeadlessContext {
    context: Rc<Context>,
}

impl HeadlessContext {
    /// Makes a context on the first EGL device that gives an OpenGL 3.3
    /// core context, and makes it current on this thread.
    pub fn new() -> Result<Self, RenderError> {
        let devices: Vec<Device> =
            Device::query_devices().map_err(|e| RenderError::NoEglDevice(e.to_string()))?.collect();
        if devices.is_empty() {
            return Err(RenderError::NoEglDevice("EGL lists no devices".into()));
        }
        let mut failures = Vec::new();
        for device in &devices {
            match EglBackend::on_device(device) {
                Ok(backend) => {
                    // SAFETY: the context is new and only ever used on this
                    // thread (it is not Send); glium checks that it is current.
                    let context = unsafe { Context::new(backend, true, DebugCallbackBehavior::Ignore) }
                        .map_err(|e| RenderError::Incompatible(e.to_string()))?;
                    return Ok(Self { context });
                }
                Err(e) => failures.push(format!("{}: {e}", device.name().unwrap_or("unnamed device"))),
            }
        }
        Err(RenderError::NoContext(failures.join("; ")))
    }

    /// The GL renderer string, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    pub fn renderer(&self) -> &str {
        self.context.get_opengl_renderer_string()
    }

    /// Waits until every GL command issued so far has completed.
    pub fn finish(&self) {
        self.context.finish();
    }
}

impl Facade for HeadlessContext {
    fn get_context(&self) -> &Rc<Context> {
        &self.context
    }
}

/// The glue glium needs: the EGL context and its display (dropped in that order).
struct EglBackend {
    context: PossiblyCurrentContext,
    display: Display,
}

impl EglBackend {
    fn on_device(device: &Device) -> Result<Self, glutin::error::Error> {
        // SAFETY: no native display is passed; the device came from EGL.
        let display = unsafe { Display::with_device(device, None) }?;
        let template =
            ConfigTemplateBuilder::new().with_surface_type(ConfigSurfaceTypes::empty()).with_depth_size(24).build();
        // SAFETY: the template names no native window.
        let config = unsafe { display.find_configs(template) }?
            .next()
            .ok_or_else(|| glutin::error::Error::from(glutin::error::ErrorKind::BadConfig))?;
        let attributes = ContextAttributesBuilder::new()
            .with_profile(GlProfile::Core)
            .with_context_api(ContextApi::OpenGl(Some(Version::new(3, 3))))
            .build(None);
        // SAFETY: the config belongs to this display and no window is involved.
        let context = unsafe { display.create_context(&config, &attributes) }?.make_current_surfaceless()?;
        Ok(Self { context, display })
    }
}

// SAFETY: the context is made current before glium loads functions, and the
// backend reports currency truthfully; there is no surface to swap or resize.
unsafe impl Backend for EglBackend {
    fn swap_buffers(&self) -> Result<(), glium::SwapBuffersError> {
        Ok(())
    }

    unsafe fn get_proc_address(&self, symbol: &str) -> *const c_void {
        match CString::new(symbol) {
            Ok(symbol) => self.display.get_proc_address(&symbol),
            Err(_) => std::ptr::null(),
        }
    }

    /// There is no default framebuffer; glium sees a 1x1 one.
    fn get_framebuffer_dimensions(&self) -> (u32, u32) {
        (1, 1)
    }

    fn resize(&self, _new_size: (u32, u32)) {}

    fn is_current(&self) -> bool {
        self.context.is_current()
    }

    unsafe fn make_current(&self) {
        if let Err(e) = self.context.make_current_surfaceless() {
            panic!("the headless EGL context could not be made current: {e}");
        }
    }
}
