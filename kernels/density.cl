// Density (by kernel summation, or carried by the continuity equation) and
// pressure by the equation of state.

inline float equation_of_state(float rho) {
#if EOS_LINEAR
    // Desbrun & Gascuel 1996, as in Mueller et al. 2003 and the thesis.
    return STIFFNESS * (rho - REST_DENSITY);
#elif EOS_TAIT
    // Monaghan 1994; Becker & Teschner 2007.
    float p = TAIT_B * (powr(rho / REST_DENSITY, TAIT_GAMMA) - 1.0f) + BACKGROUND_PRESSURE;
#if CLAMP_NEGATIVE_PRESSURE
    p = fmax(p, 0.0f);
#endif
    return p;
#else
#error "no equation of state chosen (EOS_LINEAR or EOS_TAIT)"
#endif
}

// Summation: rho_i = m_i W(0) + sum_j w_j W(|x_i - x_j|), w_j = m_j for
// fluid and Psi_j = rho0 V_j for boundary neighbours (position.w holds it).
// Continuity: rho_i is the state; only the pressure is computed here.
__kernel void compute_density_pressure(__global const float4* position, __global const float4* velocity,
                                       __global const uint* neighbours, __global const uint* neighbour_count,
                                       __global float* density, __global float* pressure, uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count) return;
    if (IS_BOUNDARY(velocity[i])) {
#if DENSITY_SUMMATION
        density[i] = REST_DENSITY;
#endif
        pressure[i] = 0.0f;
        return;
    }
#if DENSITY_SUMMATION
    float4 p = position[i];
    float rho = p.w * kernel_w(0.0f);
    uint count = neighbour_count[i];
    for (uint k = 0; k < count; ++k) {
        float4 q = position[neighbours[NEIGHBOUR_SLOT(i, k)]];
        rho += q.w * kernel_w(length(displacement(p, q)));
    }
    density[i] = rho;
#else
    float rho = density[i];
#endif
    pressure[i] = equation_of_state(rho);
}

// Boundary particles' weight Psi_b = rho0 / sum_{k in boundary} W_bk
// (Akinci et al. 2012, eq. 4-5), written into position.w. Run once: the
// boundary is static.
__kernel void compute_boundary_volume(__global float4* position, __global const float4* velocity,
                                      __global const uint* neighbours, __global const uint* neighbour_count,
                                      uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count || !IS_BOUNDARY(velocity[i])) return;
    float4 p = position[i];
    float sum = kernel_w(0.0f);
    uint count = neighbour_count[i];
    for (uint k = 0; k < count; ++k) {
        uint j = neighbours[NEIGHBOUR_SLOT(i, k)];
        if (IS_BOUNDARY(velocity[j])) sum += kernel_w(length(displacement(p, position[j])));
    }
    position[i].w = REST_DENSITY / sum;
}
