//! The uniform grid of the neighbour search a scene asks for, shared by the
//! host and (as `-D` options, `sph::Model::defines`) the kernels.

use super::validate::MAX_GRID_CELLS;
use super::{CellOrder, CellWidth, NeighbourSearch, Scene, Walls};

/// Cells covering the domain and, with boundary-particle walls, the
/// boundary layers behind it: at least twice the support radius wide for
/// the octant search, at least the support radius (or half of it, as the
/// scene's `cell_width` says) for the cell list. A 2D grid has one layer of
/// cells around the plane z = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    pub dimensions: usize,
    pub min: [f64; 3],
    pub size: [f64; 3],
    pub cells: [usize; 3],
    pub cell_size: [f64; 3],
    pub periodic: [bool; 3],
    pub order: CellOrder,
    /// Cells on each side of a particle's own that hold its neighbours (the
    /// cell list: 1, or 2 with half-width cells; the octant map: 1).
    pub reach: usize,
}

impl Grid {
    /// The scene's grid. `cell_width: Auto` takes half-width cells in 3D
    /// unless their grid would be too large to build (over
    /// `MAX_GRID_CELLS` cells or keys), and then whole ones.
    pub fn new(scene: &Scene) -> Self {
        match scene.physics.neighbour_search {
            NeighbourSearch::OctantMap => Self::with_reach(scene, 1),
            NeighbourSearch::CellList => {
                let grid = Self::with_reach(scene, scene.physics.cell_width.reach(scene.dimensions));
                let too_large =
                    |g: &Grid| g.cell_count() as u64 > MAX_GRID_CELLS || g.key_count() as u64 > MAX_GRID_CELLS;
                if scene.physics.cell_width == CellWidth::Auto && grid.reach > 1 && too_large(&grid) {
                    Self::with_reach(scene, 1)
                } else {
                    grid
                }
            }
        }
    }

    /// The grid with cells `reach` to a support radius (the octant map's are
    /// two support radii wide whatever `reach`).
    fn with_reach(scene: &Scene, reach: usize) -> Self {
        let periodic = scene.periodic.axes();
        let pad = match scene.physics.walls {
            Walls::BoundaryParticles { layers, .. } => layers as f64 * scene.spacing,
            Walls::Reflect { .. } => 0.0,
        };
        let width = match scene.physics.neighbour_search {
            NeighbourSearch::OctantMap => 2.0,
            NeighbourSearch::CellList => 1.0 / reach as f64,
        } * scene.support_radius();
        let dimensions = scene.dimensions as usize;
        let mut grid = Grid {
            dimensions,
            min: [-0.5; 3],
            size: [1.0; 3],
            cells: [1; 3],
            cell_size: [1.0; 3],
            periodic,
            order: scene.physics.cell_order,
            reach,
        };
        for a in 0..dimensions {
            let pad = if periodic[a] { 0.0 } else { pad };
            grid.min[a] = scene.domain.min[a] - pad;
            grid.size[a] = scene.domain.max[a] - scene.domain.min[a] + 2.0 * pad;
            let n = (grid.size[a] / width).floor();
            grid.cells[a] = if n.is_finite() && n >= 1.0 { n.min(1e9) as usize } else { 1 };
            grid.cell_size[a] = grid.size[a] / grid.cells[a] as f64;
        }
        grid
    }

    /// Cells in the grid (saturating: a grid too large to count is refused by validation).
    pub fn cell_count(&self) -> usize {
        self.cells.iter().fold(1usize, |n, &c| n.saturating_mul(c))
    }

    /// Bits of the cell coordinate along each axis in a Morton key.
    pub fn axis_key_bits(&self) -> [u32; 3] {
        self.cells.map(|n| usize::BITS - (n.max(1) - 1).leading_zeros())
    }

    /// The size of the key space: the cell count with the index order,
    /// 2^(bits of all axes) with the Morton order (saturating).
    pub fn key_count(&self) -> usize {
        match self.order {
            CellOrder::Index => self.cell_count(),
            CellOrder::Morton => {
                let bits: u32 = self.axis_key_bits().iter().sum();
                if bits >= usize::BITS - 1 { usize::MAX } else { 1 << bits }
            }
        }
    }

    /// Cells a particle searches with the octant map: the 2^D cells towards its octant.
    pub fn search_cells(&self) -> usize {
        1 << self.dimensions
    }

    /// Entries of the voxel-neighbour table per cell: 2^D octants of 2^D cells
    /// (64 in 3D, 16 in 2D).
    pub fn search_table(&self) -> usize {
        self.search_cells() * self.search_cells()
    }

    /// Bits needed for a key (the sort key width).
    pub fn key_bits(&self) -> u32 {
        (usize::BITS - (self.key_count().max(2) - 1).leading_zeros()).max(1)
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

    /// The key particles in cell c are sorted by (as `cell_key` in kernels/common.cl).
    pub fn cell_key(&self, c: [usize; 3]) -> usize {
        match self.order {
            CellOrder::Index => self.cell_index(c),
            CellOrder::Morton => {
                let bits = self.axis_key_bits();
                let mut key = 0;
                let mut bit = 0;
                for level in 0..bits.iter().copied().max().unwrap_or(0) {
                    for a in 0..3 {
                        if level < bits[a] {
                            key |= ((c[a] >> level) & 1) << bit;
                            bit += 1;
                        }
                    }
                }
                key
            }
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::parse_scene;

    fn grid(search: &str, order: &str) -> Grid {
        grid_with(search, order, "SupportRadius")
    }

    fn grid_with(search: &str, order: &str, width: &str) -> Grid {
        grid_at(search, order, width, 0.01)
    }

    /// The grid of a 1 x 0.5 x 0.32 m box with smoothing length `h` (Wendland: support 2h).
    fn grid_at(search: &str, order: &str, width: &str, h: f64) -> Grid {
        Grid::new(&parse_scene(std::path::Path::new("inline"), &box_scene(search, order, width, h)).unwrap())
    }

    fn box_scene(search: &str, order: &str, width: &str, h: f64) -> String {
        format!(
            r#"Scene(
                name: "grid",
                domain: (min: (0.0, 0.0, 0.0), max: (1.0, 0.5, 0.32)),
                spacing: {h},
                fluid: [(min: (0.0, 0.0, 0.0), max: (0.01, 0.01, 0.01))],
                physics: (smoothing_length: Metres({h}), kernel: Wendland, equation_of_state: Tait(speed_of_sound: 20.0),
                          time_step: Fixed(0.001), neighbour_search: {search}, cell_order: {order},
                          cell_width: {width}),
            )"#
        )
    }

    #[test]
    fn cell_list_cells_are_one_support_radius_or_half_and_octant_cells_two() {
        // support 0.02 m
        assert_eq!(grid("CellList", "Index").cells, [50, 25, 16]);
        assert_eq!(grid("CellList", "Index").reach, 1);
        let half = grid_with("CellList", "Index", "HalfSupportRadius");
        assert_eq!((half.cells, half.reach), ([100, 50, 32], 2));
        // the default: half cells in 3D, whole ones in 2D
        assert_eq!(grid_with("CellList", "Index", "Auto"), half);
        assert_eq!((CellWidth::Auto.reach(3), CellWidth::Auto.reach(2)), (2, 1));
        // support 1.5 mm: 47M whole cells, 378M half ones, over MAX_GRID_CELLS
        let auto = grid_at("CellList", "Index", "Auto", 0.00075);
        assert_eq!((auto.cells, auto.reach), ([666, 333, 213], 1));
        let asked =
            parse_scene(std::path::Path::new("inline"), &box_scene("CellList", "Index", "HalfSupportRadius", 0.00075));
        assert!(asked.unwrap_err().message.contains("cell_width: SupportRadius makes them twice as wide"));
        assert_eq!(grid("OctantMap", "Index").cells, [25, 12, 8]);
    }

    #[test]
    fn morton_keys_are_a_permutation_of_the_cells_within_the_key_space() {
        let g = grid("CellList", "Morton");
        // 6, 5 and 4 bits: 2^15 keys
        assert_eq!(g.axis_key_bits(), [6, 5, 4]);
        assert_eq!(g.key_count(), 1 << 15);
        let mut seen = std::collections::HashSet::new();
        for z in 0..g.cells[2] {
            for y in 0..g.cells[1] {
                for x in 0..g.cells[0] {
                    let key = g.cell_key([x, y, z]);
                    assert!(key < g.key_count());
                    assert!(seen.insert(key), "two cells share key {key}");
                }
            }
        }
        // the lowest bits interleave x, y, z; above z's 4 bits only x and y remain, above y's 5 only x
        assert_eq!(g.cell_key([1, 0, 0]), 1);
        assert_eq!(g.cell_key([0, 1, 0]), 2);
        assert_eq!(g.cell_key([0, 0, 1]), 4);
        assert_eq!(g.cell_key([16, 0, 0]), 1 << 12);
        assert_eq!(g.cell_key([0, 16, 0]), 1 << 13);
        assert_eq!(g.cell_key([32, 0, 0]), 1 << 14);
        assert_eq!(grid("CellList", "Index").cell_key([3, 2, 1]), 3 + 50 * (2 + 25));
    }
}
