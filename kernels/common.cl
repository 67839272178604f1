// Definitions shared by every SPH kernel. The host defines the grid, the
// domain and the model with -D options (game/src/sph/model.rs); nothing
// here branches on the model at run time.
//
// Two sets of particles, with index spaces of their own:
//   fluid particles, re-sorted by cell every step (`particle_count` of them):
//     position: xyz in metres, w = the particle's mass rho V (its initial
//               density and lattice cell's volume)
//     velocity: xyz in m/s (w unused)
//     particle_id: the particle's index in the scene (stable across steps)
//     density: carried by the continuity equation, or summed each step
//   boundary particles (walls and obstacles), static, sorted by cell once:
//     boundary_position: xyz in metres, w = rho0 V_b (V_b the particle's
//               lattice cell), or with summation density Akinci et al.'s
//               (2012) Psi_b
// Both positions' w is the particle's mass as its neighbours see it, read
// and written through mass_of (the host's twin: sph::pipeline::mass_of).
// Each set has its cell table (`cell_start`, `boundary_cell_start`): the
// particles of the cell with sort key k are [start[k], start[k + 1]).

#define mass_of(p) ((p).w)

#define CELL_COUNT (GRID_CELLS_X * GRID_CELLS_Y * GRID_CELLS_Z)

// The integer cell of a position, clamped into the grid.
inline int4 cell_of(float4 p) {
    int cx = (int)floor((p.x - GRID_MIN_X) / CELL_SIZE_X);
    int cy = (int)floor((p.y - GRID_MIN_Y) / CELL_SIZE_Y);
    int cz = (int)floor((p.z - GRID_MIN_Z) / CELL_SIZE_Z);
    return (int4)(clamp(cx, 0, GRID_CELLS_X - 1), clamp(cy, 0, GRID_CELLS_Y - 1), clamp(cz, 0, GRID_CELLS_Z - 1), 0);
}

// The cell's index with x fastest (the voxel table of the octant search).
inline int cell_index(int4 c) {
    return c.x + GRID_CELLS_X * (c.y + GRID_CELLS_Y * c.z);
}

// The key particles are sorted by: the cell index (x fastest, so the cells
// of an x-row are consecutive keys), or with CELL_ORDER_MORTON the cell's
// Z-order code: the bits of x, y and z interleaved from the lowest up, each
// axis with as many bits as its cell count needs (KEY_BITS_*), so that cells
// near in space are near in memory (Morton 1966). Twin: Grid::cell_key.
inline uint cell_key(int4 c) {
#if CELL_ORDER_MORTON
    uint key = 0;
    int bit = 0;
    for (int level = 0; level < KEY_LEVELS; ++level) {
        if (level < KEY_BITS_X) key |= (uint)((c.x >> level) & 1) << bit++;
        if (level < KEY_BITS_Y) key |= (uint)((c.y >> level) & 1) << bit++;
        if (level < KEY_BITS_Z) key |= (uint)((c.z >> level) & 1) << bit++;
    }
    return key;
#else
    return (uint)cell_index(c);
#endif
}

// The displacement a - b, by the minimum image on periodic axes.
inline float3 displacement(float4 a, float4 b) {
    float3 d = a.xyz - b.xyz;
#if PERIODIC_X
    d.x -= DOMAIN_SIZE_X * rint(d.x / DOMAIN_SIZE_X);
#endif
#if PERIODIC_Y
    d.y -= DOMAIN_SIZE_Y * rint(d.y / DOMAIN_SIZE_Y);
#endif
#if PERIODIC_Z
    d.z -= DOMAIN_SIZE_Z * rint(d.z / DOMAIN_SIZE_Z);
#endif
    return d;
}
