//! The uniform grid of the neighbour search, shared by the host and (as
//! `-D` options) the kernels.

use crate::scene::{Scene, Walls};

/// Cells at least twice the support radius wide, covering the domain and,
/// with boundary-particle walls, the boundary layers behind it. A 2D grid
/// has one layer of cells around the plane z = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    pub dimensions: usize,
    pub min: [f64; 3],
    pub size: [f64; 3],
    pub cells: [usize; 3],
    pub cell_size: [f64; 3],
    pub periodic: [bool; 3],
}

impl Grid {
    pub fn new(scene: &Scene) -> Self {
        let periodic = scene.periodic.axes();
        let pad = match scene.physics.walls {
            Walls::BoundaryParticles { layers } => layers as f64 * scene.spacing,
            Walls::Reflect { .. } => 0.0,
        };
        let support = scene.support_radius();
        let dimensions = scene.dimensions as usize;
        let mut grid =
            Grid { dimensions, min: [-0.5; 3], size: [1.0; 3], cells: [1; 3], cell_size: [1.0; 3], periodic };
        for a in 0..dimensions {
            let pad = if periodic[a] { 0.0 } else { pad };
            grid.min[a] = scene.domain.min[a] - pad;
            grid.size[a] = scene.domain.max[a] - scene.domain.min[a] + 2.0 * pad;
            let n = (grid.size[a] / (2.0 * support)).floor();
            grid.cells[a] = if n.is_finite() && n >= 1.0 { n.min(1e9) as usize } else { 1 };
            grid.cell_size[a] = grid.size[a] / grid.cells[a] as f64;
        }
        grid
    }

    pub fn cell_count(&self) -> usize {
        self.cells.iter().product()
    }

    /// Cells a particle searches: the 2^D cells towards its octant (quadrant in 2D).
    pub fn search_cells(&self) -> usize {
        1 << self.dimensions
    }

    /// Entries of the voxel-neighbour table per cell: 2^D octants of 2^D cells
    /// (64 in 3D, 16 in 2D).
    pub fn search_table(&self) -> usize {
        self.search_cells() * self.search_cells()
    }

    /// Bits needed for a cell index (the sort's key width).
    pub fn key_bits(&self) -> u32 {
        (usize::BITS - (self.cell_count().max(2) - 1).leading_zeros()).max(1)
    }

    /// The cell of a point, clamped into the grid (as `cell_of` in kernels/common.cl).
    pub fn cell_coords(&self, p: [f64; 3]) -> [usize; 3] {
        let mut c = [0; 3];
        for a in 0..3 {
            let v = ((p[a] - self.min[a]) / self.cell_size[a]).floor();
            c[a] = v.clamp(0.0, (self.cells[a] - 1) as f64) as usize;
        }
        c
    }

    pub fn cell_index(&self, c: [usize; 3]) -> usize {
        c[0] + self.cells[0] * (c[1] + self.cells[1] * c[2])
    }

    /// The displacement a - b by the minimum image on periodic axes.
    pub fn displacement(&self, a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        let mut d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        for (axis, value) in d.iter_mut().enumerate() {
            if self.periodic[axis] {
                *value -= self.size[axis] * (*value / self.size[axis]).round();
            }
        }
        d
    }
}
