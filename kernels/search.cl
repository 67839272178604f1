// Visiting the neighbours of a fluid particle, over either search the scene
// chooses. Every interaction kernel (density, density rate, forces,
// shifting) is written once against
//
//   FOR_EACH_FLUID_NEIGHBOUR(i, p_i, j, p_j, d, r) { ... } END_FOR_EACH_NEIGHBOUR
//   FOR_EACH_BOUNDARY_NEIGHBOUR(i, p_i, b, p_b, d, r) { ... } END_FOR_EACH_NEIGHBOUR
//
// which visit each fluid particle j != i (each boundary particle b) with
// r = |d| < SUPPORT_RADIUS, d = x_i - x_j by the minimum image, p_j its
// position (w: mass), boundary_wall[b] the boundary particle's wall site
// (xyz: the wall's unit normal into the fluid, w: its depth below the wall's
// surface), WALL_VELOCITY(b) its velocity. `continue` in the body skips to
// the next neighbour.
// The kernel takes NEIGHBOUR_SEARCH_ARGS and `position`, `particle_count`.
//
// NEIGHBOUR_SEARCH_OCTANT_MAP (the thesis): the lists neighbour_map stored,
//   fluid neighbours in slots [0, count.x), boundary ones in [count.x, count.y).
// NEIGHBOUR_SEARCH_CELL_LIST: no stored list. Cells are at least the support
//   radius wide (CELL_REACH 1), or half of it (CELL_REACH 2), so the
//   neighbours lie in the (2 CELL_REACH + 1)^D cells around the particle's;
//   with the cells numbered x fastest the cells of an x-row are one range
//   of sorted particles, so a particle scans (2 CELL_REACH + 1)^(D-1)
//   ranges (as DualSPHysics does), one per cell with the Morton order.

#define NEIGHBOUR_SEARCH_ARGS                                                                                 \
    __global const float4 *boundary_position, __global const float4 *boundary_wall,                          \
        __global const float4 *boundary_velocity, __global const uint *cell_start,                           \
        __global const uint *boundary_cell_start, __global const uint *neighbours,                           \
        __global const uint2 *neighbour_count

// The velocity of boundary particle b: its obstacle's, when it moves
// (motion.cl); walls at rest are read as nothing at all.
#if MOVING_BODIES
#define WALL_VELOCITY(b) (boundary_velocity[b].xyz)
#else
#define WALL_VELOCITY(b) ((float3)(0.0f))
#endif

// Where the k-th neighbour of particle i is stored in the octant map:
// interleaved (k-major) on GPUs, so the work-items of a group read
// consecutive entries; particle-major on CPUs, where one work-item's list
// then sits in one run of cache lines.
#if NEIGHBOURS_INTERLEAVED
#define NEIGHBOUR_SLOT(i, k) ((k) * particle_count + (i))
#else
#define NEIGHBOUR_SLOT(i, k) ((i) * NEIGHBOURS_TO_FIND + (k))
#endif

// Cells scanned along each axis: the particle's and CELL_REACH each side.
#define CELL_SPAN (2 * CELL_REACH + 1)

// The cell `offset` (-CELL_REACH .. CELL_REACH) cells from c along an axis
// of n cells, or -1 where the grid ends on a wall axis. A periodic axis
// wraps; on one of fewer than CELL_SPAN cells each distinct cell is visited
// once (the offsets from -CELL_REACH up to n - 1 - CELL_REACH).
inline int neighbour_cell(int c, int offset, int n, int periodic) {
    if (periodic) {
        if (n < CELL_SPAN && offset + CELL_REACH >= n) return -1;
        return ((c + offset) % n + n) % n;
    }
    int v = c + offset;
    return (v >= 0 && v < n) ? v : -1;
}

#if CELL_ORDER_MORTON
#define SEARCH_ROWS (DIMENSIONS == 3 ? CELL_SPAN * CELL_SPAN * CELL_SPAN : CELL_SPAN * CELL_SPAN)
#else
#define SEARCH_ROWS (DIMENSIONS == 3 ? CELL_SPAN * CELL_SPAN : CELL_SPAN)
#endif
// A scene without walls of boundary particles scans no boundary cells.
#define BOUNDARY_ROWS (BOUNDARY_PARTICLES ? SEARCH_ROWS : 0)
// Ranges per row: a row of the index order wraps across a periodic x face
// in two parts.
#define ROW_PARTS (!CELL_ORDER_MORTON && PERIODIC_X ? 2 : 1)

// The particle ranges (x..y and z..w) of row `row` of the cells around
// cell c in the cell table `starts`. With the cell index order a row is
// the x-row (c.x - CELL_REACH .. c.x + CELL_REACH) at one (dy, dz), one
// range of keys, split in two where it wraps across a periodic x face;
// with the Morton order a row is a single cell.
inline uint4 row_ranges(__global const uint* starts, int4 c, int row) {
#if CELL_ORDER_MORTON
    int dx = row % CELL_SPAN - CELL_REACH;
    int dy = (row / CELL_SPAN) % CELL_SPAN - CELL_REACH;
    int dz = DIMENSIONS == 3 ? row / (CELL_SPAN * CELL_SPAN) - CELL_REACH : 0;
    int x = neighbour_cell(c.x, dx, GRID_CELLS_X, PERIODIC_X);
    int y = neighbour_cell(c.y, dy, GRID_CELLS_Y, PERIODIC_Y);
    int z = neighbour_cell(c.z, dz, GRID_CELLS_Z, PERIODIC_Z);
    if (x < 0 || y < 0 || z < 0) return (uint4)(0);
    uint key = cell_key((int4)(x, y, z, 0));
    return (uint4)(starts[key], starts[key + 1], 0, 0);
#else
    int dy = row % CELL_SPAN - CELL_REACH;
    int dz = DIMENSIONS == 3 ? row / CELL_SPAN - CELL_REACH : 0;
    int y = neighbour_cell(c.y, dy, GRID_CELLS_Y, PERIODIC_Y);
    int z = neighbour_cell(c.z, dz, GRID_CELLS_Z, PERIODIC_Z);
    if (y < 0 || z < 0) return (uint4)(0);
    uint base = GRID_CELLS_X * (y + GRID_CELLS_Y * z);
    int lo = c.x - CELL_REACH, hi = c.x + CELL_REACH;
    uint4 out = (uint4)(0);
#if PERIODIC_X
    if (GRID_CELLS_X <= CELL_SPAN) {
        // the row's cells are the whole row
        lo = 0;
        hi = GRID_CELLS_X - 1;
    } else if (lo < 0) {
        // cells GRID_CELLS_X + lo .. GRID_CELLS_X - 1 across the low face
        out.zw = (uint2)(starts[base + GRID_CELLS_X + lo], starts[base + GRID_CELLS_X]);
        lo = 0;
    } else if (hi >= GRID_CELLS_X) {
        // cells 0 .. hi - GRID_CELLS_X across the high face
        out.zw = (uint2)(starts[base], starts[base + hi - GRID_CELLS_X + 1]);
        hi = GRID_CELLS_X - 1;
    }
#else
    lo = max(lo, 0);
    hi = min(hi, GRID_CELLS_X - 1);
#endif
    out.xy = (uint2)(starts[base + lo], starts[base + hi + 1]);
    return out;
#endif
}

// Every point of `points` (cell table `starts`) within the support radius of
// p_i in the CELL_SPAN^D cells around its cell, but those for which `skip` holds
// (`rows`: SEARCH_ROWS, or 0 for a set known to be empty). Used by the
// cell-list search, and by compute_boundary_volume with either search.
#define FOR_EACH_IN_CELLS(starts, points, p_i, j, p_j, d, r, skip, rows)                                     \
    {                                                                                                         \
        int4 cell_ = cell_of(p_i);                                                                            \
        for (int row_ = 0; row_ < (rows); ++row_) {                                                           \
            uint4 ranges_ = row_ranges(starts, cell_, row_);                                                  \
            for (int part_ = 0; part_ < ROW_PARTS; ++part_) {                                                 \
                uint end_ = part_ ? ranges_.w : ranges_.y;                                                    \
                for (uint j = part_ ? ranges_.z : ranges_.x; j < end_; ++j) {                                 \
                    if (skip) continue;                                                                       \
                    float4 p_j = points[j];                                                                   \
                    float3 d = displacement(p_i, p_j);                                                        \
                    float r2_ = dot(d, d);                                                                    \
                    if (r2_ >= SUPPORT_RADIUS * SUPPORT_RADIUS) continue;                                     \
                    float r = sqrt(r2_);
#define END_FOR_EACH_IN_CELLS                                                                                 \
    }                                                                                                         \
    }                                                                                                         \
    }                                                                                                         \
    }

#if NEIGHBOUR_SEARCH_CELL_LIST
#define FOR_EACH_FLUID_NEIGHBOUR(i, p_i, j, p_j, d, r)                                                        \
    FOR_EACH_IN_CELLS(cell_start, position, p_i, j, p_j, d, r, j == (i), SEARCH_ROWS)
#define FOR_EACH_BOUNDARY_NEIGHBOUR(i, p_i, b, p_b, d, r)                                                     \
    FOR_EACH_IN_CELLS(boundary_cell_start, boundary_position, p_i, b, p_b, d, r, false, BOUNDARY_ROWS)
#define END_FOR_EACH_NEIGHBOUR END_FOR_EACH_IN_CELLS
#elif NEIGHBOUR_SEARCH_OCTANT_MAP
#define FOR_EACH_STORED(i, p_i, j, p_j, d, r, points, first, last)                                            \
    {                                                                                                         \
        uint2 count_ = neighbour_count[i];                                                                    \
        for (uint k_ = (first); k_ < (last); ++k_) {                                                          \
            uint j = neighbours[NEIGHBOUR_SLOT(i, k_)];                                                       \
            float4 p_j = points[j];                                                                           \
            float3 d = displacement(p_i, p_j);                                                                \
            float r = length(d);
#define FOR_EACH_FLUID_NEIGHBOUR(i, p_i, j, p_j, d, r)                                                        \
    FOR_EACH_STORED(i, p_i, j, p_j, d, r, position, 0, count_.x)
#define FOR_EACH_BOUNDARY_NEIGHBOUR(i, p_i, b, p_b, d, r)                                                     \
    FOR_EACH_STORED(i, p_i, b, p_b, d, r, boundary_position, count_.x, count_.y)
#define END_FOR_EACH_NEIGHBOUR                                                                                \
    }                                                                                                         \
    }
#else
#error "no neighbour search chosen (NEIGHBOUR_SEARCH_OCTANT_MAP or NEIGHBOUR_SEARCH_CELL_LIST)"
#endif
