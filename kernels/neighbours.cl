// The neighbour map of the thesis (NEIGHBOUR_SEARCH_OCTANT_MAP): up to
// NEIGHBOURS_TO_FIND neighbours of each fluid particle within the support
// radius, from the 2^D cells of its octant: first the fluid ones (sorted
// index order), then the boundary ones, which share the cap. count.x is
// the number of fluid neighbours kept, count.y of all kept. Particles with
// more neighbours than fit are counted in `overflow` (and keep the first
// ones found).
#if NEIGHBOUR_SEARCH_OCTANT_MAP

// Appends the points of `points` (cell table `starts`) within the support
// radius of p from the octant's cells to the list of particle i.
inline uint append_octant(__global const float4* points, __global const uint* starts,
                          __global const int* voxel_neighbours, int table, float4 p, uint i, int skip_self,
                          __global uint* neighbours, uint found, uint particle_count) {
    for (int k = 0; k < SEARCH_CELLS; ++k) {
        int other = voxel_neighbours[table + k];
        if (other < 0) continue;
        uint end = starts[other + 1];
        for (uint j = starts[other]; j < end; ++j) {
            if (skip_self && j == i) continue;
            float3 d = displacement(p, points[j]);
            if (dot(d, d) < SUPPORT_RADIUS * SUPPORT_RADIUS) {
                if (found < NEIGHBOURS_TO_FIND) neighbours[NEIGHBOUR_SLOT(i, found)] = j;
                ++found;
            }
        }
    }
    return found;
}

__kernel void neighbour_map(__global const float4* position, __global const float4* boundary_position,
                            __global const uint* cell_start, __global const uint* boundary_cell_start,
                            __global const int* voxel_neighbours, __global uint* neighbours,
                            __global uint2* neighbour_count, __global uint* overflow, uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count) return;
    float4 p = position[i];
    int4 c = cell_of(p);
    int octant = ((p.x - GRID_MIN_X - c.x * CELL_SIZE_X) >= 0.5f * CELL_SIZE_X ? 1 : 0)
               | ((p.y - GRID_MIN_Y - c.y * CELL_SIZE_Y) >= 0.5f * CELL_SIZE_Y ? 2 : 0)
#if DIMENSIONS == 3
               | ((p.z - GRID_MIN_Z - c.z * CELL_SIZE_Z) >= 0.5f * CELL_SIZE_Z ? 4 : 0)
#endif
               ;
    int table = cell_index(c) * SEARCH_TABLE + octant * SEARCH_CELLS;
    uint found = append_octant(position, cell_start, voxel_neighbours, table, p, i, 1, neighbours, 0, particle_count);
    uint fluid = min(found, (uint)NEIGHBOURS_TO_FIND);
#if BOUNDARY_PARTICLES
    found = append_octant(boundary_position, boundary_cell_start, voxel_neighbours, table, p, i, 0, neighbours, found,
                          particle_count);
#endif
    neighbour_count[i] = (uint2)(fluid, min(found, (uint)NEIGHBOURS_TO_FIND));
    if (found > NEIGHBOURS_TO_FIND) atomic_inc(overflow);
}
#endif
