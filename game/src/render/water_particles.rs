//! The fluid as the billboard renderer takes it: f32 positions, one
//! scalar per particle with its colour range, and the sphere radius.

use engine::render::{Legend, Particles};

use crate::components::{ColorField, WaterRenderDef};
use crate::scene::Scene;
use crate::sph::{FluidView, ViewField};

/// Density is coloured over rest density * (1 -/+ this): blue where the
/// fluid is 2% expanded, white at rest, red at 2% compressed.
pub const DENSITY_SPREAD: f64 = 0.02;

/// The particles of one frame, coloured by a [`ColorField`]:
///
/// | field | value | blue .. white .. red |
/// |---|---|---|
/// | `Speed` | \|v\| | 0 .. [`Scene::reference_speed`] (white at half) |
/// | `Density` | rho | rest density * (1 - [`DENSITY_SPREAD`] .. 1 .. 1 + [`DENSITY_SPREAD`]) |
/// | `Pressure` | p | -[`Scene::reference_pressure`] .. 0 .. +[`Scene::reference_pressure`] |
///
/// Radius: half the particle spacing times `particle_scale`, so spheres of
/// scale 1 just touch on the initial lattice. 2D scenes lie in z = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct WaterParticles {
    /// Position (xyz) and the coloured value (w) of each particle.
    pub points: Vec<[f32; 4]>,
    pub value_range: [f32; 2],
    pub radius: f32,
}

impl WaterParticles {
    /// From a fluid view read back from the device.
    pub fn new(view: &FluidView, scene: &Scene, settings: &WaterRenderDef) -> Self {
        let values = match settings.color_field {
            ColorField::Speed => &view.speeds,
            ColorField::Density => &view.densities,
            ColorField::Pressure => &view.pressures,
        };
        let points = view.positions.iter().zip(values).map(|(p, &v)| [p[0], p[1], p[2], v]).collect();
        Self::packed(points, scene, settings)
    }

    /// From points already packed with the colour field's value
    /// (`Simulation::packed_view` of [`WaterParticles::view_field`]).
    pub fn packed(points: Vec<[f32; 4]>, scene: &Scene, settings: &WaterRenderDef) -> Self {
        let range = match settings.color_field {
            ColorField::Speed => [0.0, scene.reference_speed()],
            ColorField::Density => {
                let rho0 = scene.physics.rest_density;
                [rho0 * (1.0 - DENSITY_SPREAD), rho0 * (1.0 + DENSITY_SPREAD)]
            }
            ColorField::Pressure => [-scene.reference_pressure(), scene.reference_pressure()],
        };
        Self {
            points,
            value_range: range.map(|x| x as f32),
            radius: (0.5 * scene.spacing * settings.particle_scale as f64) as f32,
        }
    }

    /// The quantity the device packs for a colour field.
    pub fn view_field(field: ColorField) -> ViewField {
        match field {
            ColorField::Speed => ViewField::Speed,
            ColorField::Density => ViewField::Density,
            ColorField::Pressure => ViewField::Pressure,
        }
    }

    /// The overlay's legend for these particles coloured by `field`: what
    /// the colour shows and the values at the map's ends and middle.
    pub fn legend(&self, field: ColorField) -> Legend {
        let [low, high] = self.value_range;
        let title = match field {
            ColorField::Speed => "speed |v| (m/s)",
            ColorField::Density => "density (kg/m^3)",
            ColorField::Pressure => "pressure (Pa)",
        };
        Legend { title: title.into(), low: short(low), middle: short(0.5 * (low + high)), high: short(high) }
    }

    /// Borrowed as the engine's plain particle data.
    pub fn particles(&self) -> Particles<'_> {
        Particles { points: &self.points, value_range: self.value_range, radius: self.radius }
    }
}

/// `value` with three significant digits, as a legend label.
fn short(value: f32) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let magnitude = value.abs().log10().floor() as i32;
    if !(-2..5).contains(&magnitude) {
        return format!("{value:.2e}");
    }
    format!("{value:.*}", (2 - magnitude).max(0) as usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::parse_scene;
    use std::path::Path;

    fn scene() -> Scene {
        parse_scene(Path::new("data/scenes/dam_break_2d.ron"), include_str!("../../../data/scenes/dam_break_2d.ron"))
            .expect("the 2D dam break parses")
    }

    fn frame() -> FluidView {
        FluidView::from(&crate::sph::Frame {
            time: 0.0,
            position: vec![[0.5, 0.25, 0.0], [1.0, 0.5, 0.0]],
            velocity: vec![[3.0, 4.0, 0.0], [0.0, 0.0, 0.0]],
            density: vec![1000.0, 1010.0],
            pressure: vec![-5.0, 2000.0],
            mass: vec![1.0; 2],
        })
    }

    #[test]
    fn legends_name_the_field_and_its_range() {
        let (scene, frame) = (scene(), frame());
        let density = WaterRenderDef { color_field: ColorField::Density, ..Default::default() };
        let legend = WaterParticles::new(&frame, &scene, &density).legend(ColorField::Density);
        assert_eq!((legend.low.as_str(), legend.middle.as_str(), legend.high.as_str()), ("980", "1000", "1020"));
        assert!(legend.title.starts_with("density"));
        assert_eq!(
            (short(0.0), short(1.5), short(0.0123), short(-250000.0)),
            ("0".into(), "1.50".into(), "0.0123".into(), "-2.50e5".into())
        );
    }

    #[test]
    fn each_colour_field_picks_its_quantity_and_documented_range() {
        let (scene, frame) = (scene(), frame());
        let of =
            |color_field| WaterParticles::new(&frame, &scene, &WaterRenderDef { color_field, ..Default::default() });
        let values = |p: &WaterParticles| p.points.iter().map(|q| q[3]).collect::<Vec<_>>();
        let speed = of(ColorField::Speed);
        assert_eq!(values(&speed), [5.0, 0.0]);
        assert_eq!(speed.value_range, [0.0, scene.reference_speed() as f32]);
        let density = of(ColorField::Density);
        let rho0 = scene.physics.rest_density as f32;
        assert_eq!(values(&density), [1000.0, 1010.0]);
        assert_eq!(density.value_range, [rho0 * 0.98, rho0 * 1.02]);
        let pressure = of(ColorField::Pressure);
        assert_eq!(values(&pressure), [-5.0, 2000.0]);
        let p_ref = scene.reference_pressure() as f32;
        assert_eq!(pressure.value_range, [-p_ref, p_ref]);
        assert_eq!(
            speed.points.iter().map(|q| [q[0], q[1], q[2]]).collect::<Vec<_>>(),
            [[0.5, 0.25, 0.0], [1.0, 0.5, 0.0]]
        );
    }

    #[test]
    fn radius_is_half_the_spacing_times_the_scale() {
        let (scene, frame) = (scene(), frame());
        let settings = WaterRenderDef { particle_scale: 1.5, ..Default::default() };
        let particles = WaterParticles::new(&frame, &scene, &settings);
        assert!((particles.radius as f64 - 0.5 * scene.spacing * 1.5).abs() < 1e-9);
        assert_eq!(particles.particles().points.len(), 2);
    }
}
