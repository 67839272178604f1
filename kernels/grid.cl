// The uniform grid of the neighbour search (the thesis's voxel grid): each
// particle's cell key, the sort by key, and the cell table of the sorted
// particles. The same kernels build the boundary set's table, once.

// The octant search (the thesis): cells are at least twice the support
// radius wide, so a particle finds all its neighbours in the 2 x 2 x 2
// cells (2 x 2 in 2D) towards the octant of its cell it lies in. For each
// cell and each of its 2^D octants, the 2^D cells (itself included) a
// particle in that octant searches; -1 where the grid ends on a wall axis.
// Periodic axes wrap. Entry [cell * SEARCH_TABLE + octant * SEARCH_CELLS +
// k] (64 per cell in 3D, 16 in 2D) holds the searched cell's key, octant
// bit 0 = x upper half, bit 1 = y, bit 2 = z.
#define SEARCH_CELLS (1 << DIMENSIONS)
#define SEARCH_TABLE (SEARCH_CELLS * SEARCH_CELLS)

__kernel void find_voxel_neighbours(__global int* voxel_neighbours) {
    int cell = get_global_id(0);
    if (cell >= CELL_COUNT) return;
    int cx = cell % GRID_CELLS_X;
    int cy = (cell / GRID_CELLS_X) % GRID_CELLS_Y;
    int cz = cell / (GRID_CELLS_X * GRID_CELLS_Y);
    int periodic[3] = {PERIODIC_X, PERIODIC_Y, PERIODIC_Z};
    int cells[3] = {GRID_CELLS_X, GRID_CELLS_Y, GRID_CELLS_Z};
    int here[3] = {cx, cy, cz};
    for (int octant = 0; octant < SEARCH_CELLS; ++octant) {
        for (int k = 0; k < SEARCH_CELLS; ++k) {
            int c[3] = {cx, cy, cz};
            int valid = 1;
            for (int a = 0; a < DIMENSIONS; ++a) {
                int upper = (octant >> a) & 1;
                int step = ((k >> a) & 1) ? (upper ? 1 : -1) : 0;
                int v = here[a] + step;
                if (v < 0 || v >= cells[a]) {
                    if (periodic[a]) v = (v + cells[a]) % cells[a];
                    else valid = 0;
                }
                // A periodic axis of one cell would list its cell twice.
                if (step != 0 && v == here[a]) valid = 0;
                c[a] = v;
            }
            voxel_neighbours[cell * SEARCH_TABLE + octant * SEARCH_CELLS + k] =
                valid ? (int)cell_key((int4)(c[0], c[1], c[2], 0)) : -1;
        }
    }
}

// The cell key of each particle as a (key, value) pair for the sort.
__kernel void hash_particles(__global const float4* position, __global uint* particle_cell,
                             __global uint* particle_index, uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count) return;
    particle_cell[i] = cell_key(cell_of(position[i]));
    particle_index[i] = i;
}

// Gathers the fluid state into the sorted order (the density too when the
// continuity equation carries it from step to step). With the fused
// interaction it also predicts each particle's pressure for the forces,
// p(rho + dt d rho/dt) with the last step's rate over the step just taken
// (with `advance`; a state a run starts from, or one put back, takes p(rho)).
//
// A step enqueued after its batch stopped (its target reached, or the
// watch failed; `advance` with the record no longer running) moved
// nothing, so the sorted order is the one the state has (the sort is
// stable). Its gather copies the state as it is and trades the positions
// with the twin's, which hold the state's acceleration
// (sph::Buffers::acceleration): after the host's swap the state and its
// acceleration are the ones the batch stopped at, however many such steps
// followed, and the batch's length, which the host's timing chooses, does
// not change the run.
__kernel void sort_post_pass(__global const uint* particle_index, __global float4* position,
                             __global const float4* velocity, __global const uint* particle_id,
                             __global const float* density, __global float4* sorted_position,
                             __global float4* sorted_velocity, __global uint* sorted_particle_id,
                             __global float* sorted_density,
#if INTERACTION_FUSED
                             __global const float* density_rate, __global float* predicted_pressure,
#endif
                             __global const StepRecord* record, uint advance, uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count) return;
    if (advance && !step_running(record)) {
        float4 acceleration = sorted_position[i];
        sorted_position[i] = position[i];
        position[i] = acceleration;
        sorted_velocity[i] = velocity[i];
        sorted_particle_id[i] = particle_id[i];
#if DENSITY_CONTINUITY
        sorted_density[i] = density[i];
#endif
        return;
    }
    uint from = particle_index[i];
    sorted_position[i] = position[from];
    sorted_velocity[i] = velocity[from];
    sorted_particle_id[i] = particle_id[from];
#if DENSITY_CONTINUITY
    float rho = density[from];
    sorted_density[i] = rho;
#if INTERACTION_FUSED
    float dt = advance ? step_dt(record) : 0.0f;
    predicted_pressure[i] = equation_of_state(rho + dt * density_rate[from]);
#endif
#endif
}

#define EMPTY_CELL 0xffffffffu

// First sorted index of each key that holds particles; cell_start[KEY_COUNT]
// = the particle count. cell_start must be filled with EMPTY_CELL before.
__kernel void find_index(__global const uint* particle_cell, __global uint* cell_start, uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count) return;
    uint key = particle_cell[i];
    if (i == 0 || particle_cell[i - 1] != key) cell_start[key] = i;
    if (i == particle_count - 1) cell_start[KEY_COUNT] = particle_count;
}

// The first sorted index whose key is not below `key` (a binary search).
inline uint lower_bound(__global const uint* particle_cell, uint particle_count, uint key) {
    uint lo = 0, hi = particle_count;
    while (lo < hi) {
        uint mid = lo + (hi - lo) / 2;
        if (particle_cell[mid] < key) lo = mid + 1; else hi = mid;
    }
    return lo;
}

// Fills each empty key with the start of the next one that holds particles,
// so the particles of key k are [cell_start[k], cell_start[k + 1]). Found
// by a binary search in the sorted keys: O(log N) per empty key, however
// long the run of empty keys. With no particles at all every start is 0.
__kernel void index_post_pass(__global const uint* particle_cell, __global uint* cell_start, uint particle_count) {
    uint key = get_global_id(0);
    if (key > KEY_COUNT || cell_start[key] != EMPTY_CELL) return;
    cell_start[key] = lower_bound(particle_cell, particle_count, key);
}

// The whole cell table in one pass, each key's start by the binary search
// (the cell list's: one launch, where the thesis's find_index and
// index_post_pass build the same table after a fill).
__kernel void find_cell_starts(__global const uint* particle_cell, __global uint* cell_start, uint particle_count) {
    uint key = get_global_id(0);
    if (key > KEY_COUNT) return;
    cell_start[key] = lower_bound(particle_cell, particle_count, key);
}
