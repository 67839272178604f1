// Fickian particle shifting (Xu, Stansby & Laurence 2009; Lind et al. 2012):
// particles are moved down the gradient of the particle concentration,
//     delta r_i = -D grad C_i,   grad C_i = sum_j V_j grad W_ij,   V_j = w_j / rho_j,
// which keeps the distribution near the uniform one that the SPH sums are
// accurate on, against the clumping and pairing that strained flows (a
// Taylor-Green vortex) build up. D = A h |v|max dt, the scaling of Skillen
// et al. (2013) and Sun et al. (2017, delta+-SPH) with the fluid's largest
// speed: the shift grows with the distance the flow travels, not with the
// number of steps, and is as strong at stagnation points (where the lattice
// is strained most) as elsewhere. Velocities and densities are not
// corrected for the shift. The host runs `compute_shift` with the forces
// (at x^n) and `apply_shift` after `integrate`, and allows shifting only
// where every axis is periodic and the fluid fills the domain: at a free
// surface grad C points out of the fluid (a free surface needs its normal
// component removed, Lind et al. 2012), and at walls the missing support
// does the same.

#if SHIFTING
// grad C_i over the fluid neighbours (a shifting scene has no boundary particles).
__kernel void compute_shift(__global const float4* position, __global const float* density, NEIGHBOUR_SEARCH_ARGS,
                            __global float4* shift, uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count) return;
    float4 p_i = position[i];
    float3 grad_c = (float3)(0.0f);
    FOR_EACH_FLUID_NEIGHBOUR(i, p_i, j, p_j, d, r)
        grad_c += (mass_of(p_j) / density[j]) * kernel_grad(d, r);
    END_FOR_EACH_NEIGHBOUR
    shift[i] = (float4)(grad_c, 0.0f);
}

// D = A h |v|max dt of the step just integrated (A = SHIFT_COEFFICIENT;
// |v|max of the state it started from, still in the record). Twin:
// Model::shift_coefficient.
inline float shift_coefficient(__global const StepRecord* record) {
    return SHIFT_COEFFICIENT * SMOOTHING_LENGTH * record->max_speed * step_dt(record);
}

// x_i -= D grad C_i, wrapped on the periodic axes as `integrate` does (the
// only axes a shifting scene has), while the batch runs.
__kernel void apply_shift(__global float4* position, __global const float4* shift,
                          __global const StepRecord* record, uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count || !step_running(record)) return;
    float4 p = position[i];
    p.xyz -= shift_coefficient(record) * shift[i].xyz;
#if PERIODIC_X
    p.x = wrap(p.x, GRID_MIN_X, DOMAIN_SIZE_X);
#endif
#if PERIODIC_Y
    p.y = wrap(p.y, GRID_MIN_Y, DOMAIN_SIZE_Y);
#endif
#if PERIODIC_Z && DIMENSIONS == 3
    p.z = wrap(p.z, GRID_MIN_Z, DOMAIN_SIZE_Z);
#endif
    position[i] = p;
}
#endif
