//! The engine: a small event-driven application framework after *Game Coding
//! Complete* (McShaffry): typed events, actors assembled from components
//! declared in RON, an OpenCL compute system and an OpenGL render system.
//! It knows nothing about water; the game registers its components and events.

pub mod actor;
pub mod app;
pub mod camera;
pub mod compute;
pub mod data;
pub mod event;
pub mod input;
pub mod render;
pub mod text;
pub mod watch;
