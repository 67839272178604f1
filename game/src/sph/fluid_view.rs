//! The fluid as a viewer draws it: f32 and in the device's order, so a
//! frame of the app reads four buffers and reorders nothing.

use super::Frame;

/// Fluid particles in no particular order (the device's sorted one):
/// position, speed, density and pressure of each.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FluidView {
    pub positions: Vec<[f32; 3]>,
    pub speeds: Vec<f32>,
    pub densities: Vec<f32>,
    pub pressures: Vec<f32>,
}

impl FluidView {
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }
}

impl From<&Frame> for FluidView {
    fn from(frame: &Frame) -> Self {
        Self {
            positions: frame.position.iter().map(|p| p.map(|x| x as f32)).collect(),
            speeds: frame.velocity.iter().map(|v| v.iter().map(|c| c * c).sum::<f64>().sqrt() as f32).collect(),
            densities: frame.density.iter().map(|&rho| rho as f32).collect(),
            pressures: frame.pressure.iter().map(|&p| p as f32).collect(),
        }
    }
}
