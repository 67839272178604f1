//! Coloured line segments in world space: what a frame draws around the
//! particles so a person can see where they are (a box's outline, a floor
//! grid). `shaders/lines.*`.

use glam::{Mat4, Vec3};
use glium::backend::Facade;
use glium::index::{NoIndices, PrimitiveType};
use glium::{Depth, DepthTest, DrawParameters, Program, Surface, VertexBuffer, implement_vertex, uniform};

use super::RenderError;
use super::target::linear_program;

const VERTEX_SHADER: &str = include_str!("../../../shaders/lines.vert");
const FRAGMENT_SHADER: &str = include_str!("../../../shaders/lines.frag");

/// One segment from `from` to `to`, in one colour (linear RGB in [0, 1]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub from: Vec3,
    pub to: Vec3,
    pub color: [f32; 3],
}

/// The twelve edges of the axis-aligned box from `min` to `max` (a flat
/// box, as a 2D domain is, gives its rectangle twice, which draws the same).
pub fn box_edges(min: Vec3, max: Vec3, color: [f32; 3]) -> Vec<Segment> {
    let corner = |i: usize| {
        Vec3::new(
            if i & 1 == 0 { min.x } else { max.x },
            if i & 2 == 0 { min.y } else { max.y },
            if i & 4 == 0 { min.z } else { max.z },
        )
    };
    // corners that differ in one axis bit are joined
    (0..8)
        .flat_map(|i| [1, 2, 4].into_iter().filter(move |&bit| i & bit == 0).map(move |bit| (i, i | bit)))
        .map(|(a, b)| Segment { from: corner(a), to: corner(b), color })
        .collect()
}

/// A grid of lines on the horizontal plane `y`, over x in `x` and z in
/// `z`, `cells` cells a side (at least 1).
pub fn floor_grid(y: f32, x: [f32; 2], z: [f32; 2], cells: u32, color: [f32; 3]) -> Vec<Segment> {
    let cells = cells.max(1);
    let at = |range: [f32; 2], i: u32| range[0] + (range[1] - range[0]) * i as f32 / cells as f32;
    (0..=cells)
        .flat_map(|i| {
            [
                Segment { from: Vec3::new(at(x, i), y, z[0]), to: Vec3::new(at(x, i), y, z[1]), color },
                Segment { from: Vec3::new(x[0], y, at(z, i)), to: Vec3::new(x[1], y, at(z, i)), color },
            ]
        })
        .collect()
}

#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct LineVertex {
    position: [f32; 3],
    color: [f32; 3],
}
implement_vertex!(LineVertex, position, color);

/// Draws [`Segment`]s, depth-tested against what else the frame holds.
pub struct LineRenderer {
    program: Program,
    vertices: Option<VertexBuffer<LineVertex>>,
}

impl LineRenderer {
    /// Builds the shaders.
    pub fn new(facade: &(impl Facade + ?Sized)) -> Result<Self, RenderError> {
        Ok(Self { program: linear_program(facade, VERTEX_SHADER, FRAGMENT_SHADER)?, vertices: None })
    }

    /// Replaces the segments drawn from now on.
    pub fn set_segments(&mut self, facade: &(impl Facade + ?Sized), segments: &[Segment]) -> Result<(), RenderError> {
        let vertices: Vec<LineVertex> = segments
            .iter()
            .flat_map(|s| {
                [
                    LineVertex { position: s.from.to_array(), color: s.color },
                    LineVertex { position: s.to.to_array(), color: s.color },
                ]
            })
            .collect();
        self.vertices = if vertices.is_empty() { None } else { Some(VertexBuffer::new(facade, &vertices)?) };
        Ok(())
    }

    /// Draws the segments with the given world-to-view and projection matrices.
    pub fn draw(&self, surface: &mut impl Surface, view: Mat4, projection: Mat4) -> Result<(), RenderError> {
        let Some(vertices) = &self.vertices else { return Ok(()) };
        let uniforms = uniform! { view: view.to_cols_array_2d(), projection: projection.to_cols_array_2d() };
        let parameters = DrawParameters {
            depth: Depth { test: DepthTest::IfLessOrEqual, write: true, ..Depth::default() },
            ..DrawParameters::default()
        };
        surface.draw(vertices, NoIndices(PrimitiveType::LinesList), &self.program, &uniforms, &parameters)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_has_twelve_edges_each_along_one_axis() {
        let edges = box_edges(Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0), [1.0; 3]);
        assert_eq!(edges.len(), 12);
        for edge in &edges {
            let d = (edge.to - edge.from).abs();
            assert_eq!(d.cmpgt(Vec3::ZERO).bitmask().count_ones(), 1, "{edge:?}");
        }
        let length: f32 = edges.iter().map(|e| e.from.distance(e.to)).sum();
        assert_eq!(length, 4.0 * (1.0 + 2.0 + 3.0));
    }

    #[test]
    fn a_floor_grid_spans_its_ranges() {
        let grid = floor_grid(-1.0, [0.0, 2.0], [0.0, 1.0], 4, [0.5; 3]);
        assert_eq!(grid.len(), 10);
        assert!(grid.iter().all(|s| s.from.y == -1.0 && s.to.y == -1.0));
        let xs: Vec<f32> = grid.iter().step_by(2).map(|s| s.from.x).collect();
        assert_eq!(xs, [0.0, 0.5, 1.0, 1.5, 2.0]);
    }
}
