//! A camera that shows the whole scene, for snapshots without a camera actor.

use glam::camera::rh::proj::opengl;
use glam::camera::rh::view::look_at_mat4;
use glam::{Mat4, Vec3};

use crate::scene::Scene;

/// Room left around the domain, as a fraction of its size.
const MARGIN: f32 = 0.05;
/// Vertical field of view of the 3D overview.
const FOV_DEGREES: f32 = 45.0;

/// View and projection matrices that frame a scene's domain.
///
/// 2D (`dimensions == 2`): orthographic, looking down -Z at the z = 0 plane,
/// the domain's x-y rectangle fitted to the viewport with a 5% margin.
/// 3D: perspective from the front (+Z), a little above, at the distance
/// where the domain's bounding sphere fits the narrower field of view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Overview {
    pub view: Mat4,
    pub projection: Mat4,
}

/// A perspective camera pose (eye, target) that fits the whole domain in a
/// view of `fov_degrees` (vertical) and `aspect`. 2D scenes are seen face on
/// from +z, the x-y rectangle fitted with a 5% margin; 3D scenes from the
/// front (+z) and a little above, the domain's bounding sphere fitted to the
/// narrower field of view.
pub fn framing(scene: &Scene, fov_degrees: f32, aspect: f32) -> (Vec3, Vec3) {
    let min = Vec3::from_array(scene.domain.min.map(|x| x as f32));
    let max = Vec3::from_array(scene.domain.max.map(|x| x as f32));
    let centre = 0.5 * (min + max);
    let size = (max - min).max(Vec3::splat(scene.spacing as f32));
    let fov = fov_degrees.to_radians();
    let tan = (0.5 * fov).tan();
    if scene.dimensions == 2 {
        let centre = Vec3::new(centre.x, centre.y, 0.0);
        let half = 0.5 * (1.0 + 2.0 * MARGIN) * size;
        let distance = (half.y / tan).max(half.x / (tan * aspect));
        return (centre + distance * Vec3::Z, centre);
    }
    let radius = 0.5 * size.length() * (1.0 + MARGIN);
    let narrower = if aspect < 1.0 { 2.0 * (tan * aspect).atan() } else { fov };
    let distance = radius / (0.5 * narrower).sin();
    (centre + distance * Vec3::new(0.0, 0.35, 1.0).normalize(), centre)
}

impl Overview {
    /// For a viewport of `aspect` = width / height.
    pub fn new(scene: &Scene, aspect: f32) -> Self {
        let min = Vec3::from_array(scene.domain.min.map(|x| x as f32));
        let max = Vec3::from_array(scene.domain.max.map(|x| x as f32));
        let centre = 0.5 * (min + max);
        let size = (max - min).max(Vec3::splat(scene.spacing as f32));
        if scene.dimensions == 2 {
            let half_height = 0.5 * (1.0 + 2.0 * MARGIN) * size.y.max(size.x / aspect);
            let half_width = half_height * aspect;
            let distance = size.max_element();
            let view = look_at_mat4(centre + Vec3::Z * distance, centre, Vec3::Y);
            let projection = opengl::orthographic(
                -half_width,
                half_width,
                -half_height,
                half_height,
                0.5 * distance,
                1.5 * distance,
            );
            return Self { view, projection };
        }
        let fov = FOV_DEGREES.to_radians();
        let (eye, centre) = framing(scene, FOV_DEGREES, aspect);
        let radius = 0.5 * size.length() * (1.0 + MARGIN);
        let distance = eye.distance(centre);
        let view = look_at_mat4(eye, centre, Vec3::Y);
        let projection = opengl::perspective(fov, aspect, (distance - radius).max(0.01 * distance), distance + radius);
        Self { view, projection }
    }

    /// Where a world point lands in normalised device coordinates.
    pub fn project(&self, point: Vec3) -> Vec3 {
        (self.projection * self.view).project_point3(point)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::parse_scene;
    use std::path::Path;

    fn load(name: &str, text: &str) -> Scene {
        parse_scene(Path::new(name), text).expect("scene parses")
    }

    fn corners(scene: &Scene) -> Vec<Vec3> {
        let (min, max) = (scene.domain.min, scene.domain.max);
        (0..8)
            .map(|i| {
                let pick = |axis: usize| if i >> axis & 1 == 0 { min[axis] } else { max[axis] } as f32;
                Vec3::new(pick(0), pick(1), pick(2))
            })
            .collect()
    }

    #[test]
    fn the_whole_domain_is_in_view_in_2d_and_3d() {
        let scenes = [
            load("dam_break_2d.ron", include_str!("../../../data/scenes/dam_break_2d.ron")),
            load("dam_break_3d.ron", include_str!("../../../data/scenes/dam_break_3d.ron")),
        ];
        for scene in &scenes {
            for aspect in [16.0 / 9.0, 1.0, 0.5] {
                let overview = Overview::new(scene, aspect);
                for corner in corners(scene) {
                    let ndc = overview.project(corner);
                    assert!(
                        ndc.abs().max_element() < 1.0,
                        "{}: corner {corner} at {ndc} (aspect {aspect})",
                        scene.name
                    );
                }
            }
        }
    }

    #[test]
    fn a_2d_scene_is_seen_face_on_with_an_orthographic_lens() {
        let scene = load("dam_break_2d.ron", include_str!("../../../data/scenes/dam_break_2d.ron"));
        let overview = Overview::new(&scene, 16.0 / 9.0);
        assert_eq!(overview.projection.w_axis.w, 1.0, "orthographic");
        let forward = overview.view.inverse().transform_vector3(-Vec3::Z);
        assert!(forward.abs_diff_eq(-Vec3::Z, 1e-6), "looks down -Z: {forward}");
    }
}

#[cfg(test)]
mod framing_tests {
    use super::*;
    use crate::scene::load_scene;

    /// Every corner of the domain projects inside the view from the framing pose.
    #[test]
    fn the_framing_pose_sees_the_whole_domain_in_2d_and_3d() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes");
        for name in ["dam_break_2d.ron", "dam_break_3d.ron", "spheric_test2.ron"] {
            let scene = load_scene(&dir.join(name)).unwrap();
            for aspect in [0.5f32, 16.0 / 9.0] {
                let (eye, target) = framing(&scene, 60.0, aspect);
                let view = look_at_mat4(eye, target, Vec3::Y);
                let projection = opengl::perspective(60f32.to_radians(), aspect, 0.01, 100.0);
                let (min, max) = (scene.domain.min, scene.domain.max);
                for corner in 0..8 {
                    let pick = |a: usize| if corner >> a & 1 == 1 { max[a] } else { min[a] };
                    let z = if scene.dimensions == 2 { 0.0 } else { pick(2) };
                    let p = (projection * view).project_point3(Vec3::new(pick(0) as f32, pick(1) as f32, z as f32));
                    assert!(p.x.abs() <= 1.0 && p.y.abs() <= 1.0, "{name} aspect {aspect}: corner {corner} at {p}");
                }
            }
        }
    }
}
