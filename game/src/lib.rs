//! The fluid on the engine: components (WaterModel, WaterLogic, WaterRender,
//! and the engine's Camera) declared in actor files.

pub mod components;
