// The neighbour map of the thesis: up to NEIGHBOURS_TO_FIND neighbours of
// each particle within the support radius, in sorted-index order, from the
// 2^D cells of its octant. Particles with more neighbours than fit are
// counted in `overflow` (and keep the first ones found). Boundary particles
// get lists only when `boundary_lists` is set (once, for their volumes):
// the step never reads them.
__kernel void neighbour_map(__global const float4* position, __global const float4* velocity,
                            __global const uint* cell_start, __global const int* voxel_neighbours,
                            __global uint* neighbours, __global uint* neighbour_count, __global uint* overflow,
                            uint boundary_lists, uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count) return;
    if (!boundary_lists && IS_BOUNDARY(velocity[i])) {
        neighbour_count[i] = 0;
        return;
    }
    float4 p = position[i];
    int4 c = cell_of(p);
    int cell = cell_index(c);
    int octant = ((p.x - GRID_MIN_X - c.x * CELL_SIZE_X) >= 0.5f * CELL_SIZE_X ? 1 : 0)
               | ((p.y - GRID_MIN_Y - c.y * CELL_SIZE_Y) >= 0.5f * CELL_SIZE_Y ? 2 : 0)
#if DIMENSIONS == 3
               | ((p.z - GRID_MIN_Z - c.z * CELL_SIZE_Z) >= 0.5f * CELL_SIZE_Z ? 4 : 0)
#endif
               ;
    uint found = 0;
    for (int k = 0; k < SEARCH_CELLS; ++k) {
        int other = voxel_neighbours[cell * SEARCH_TABLE + octant * SEARCH_CELLS + k];
        if (other < 0) continue;
        uint end = cell_start[other + 1];
        for (uint j = cell_start[other]; j < end; ++j) {
            if (j == i) continue;
            float3 d = displacement(p, position[j]);
            if (dot(d, d) < SUPPORT_RADIUS * SUPPORT_RADIUS) {
                if (found < NEIGHBOURS_TO_FIND) neighbours[NEIGHBOUR_SLOT(i, found)] = j;
                ++found;
            }
        }
    }
    neighbour_count[i] = min(found, (uint)NEIGHBOURS_TO_FIND);
    if (found > NEIGHBOURS_TO_FIND) atomic_inc(overflow);
}
