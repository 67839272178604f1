// Accelerations of the fluid particles: gravity, and over the neighbours
// the pressure (pressure_term.cl), the viscosity (viscosity_term.cl) and the
// walls' pressure and viscosity (wall_pressure_term, wall_viscosity_term),
// each term in its own file; the wall terms take the velocity relative to
// the wall (a moving obstacle's, motion.cl). With DFSPH the pressure is its solver's
// (dfsph.cl), and this pass finds the other accelerations only.
__kernel void compute_acceleration(__global const float4* position, __global const float4* velocity,
                                   __global const float* density, __global const float* pressure,
                                   NEIGHBOUR_SEARCH_ARGS, __global float4* acceleration, uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count) return;
    float4 p_i = position[i];
    float3 v_i = velocity[i].xyz;
    float rho_i = density[i];
    float pressure_i = pressure[i];
    float3 a = (float3)(GRAVITY_X, GRAVITY_Y, GRAVITY_Z);
    FOR_EACH_FLUID_NEIGHBOUR(i, p_i, j, p_j, d, r)
        float3 grad = kernel_grad(d, r);
        float rho_j = density[j];
#if !PRESSURE_DFSPH
        a += pressure_term(mass_of(p_j), pressure_i, rho_i, pressure[j], rho_j) * grad;
#endif
        a += viscosity_term(d, r, grad, v_i - velocity[j].xyz, mass_of(p_j), rho_i, rho_j);
    END_FOR_EACH_NEIGHBOUR
    FOR_EACH_BOUNDARY_NEIGHBOUR(i, p_i, b, p_b, d, r)
        float3 grad = kernel_grad(d, r);
        float4 wall = boundary_wall[b];
        float3 v_ib = v_i - WALL_VELOCITY(b);
#if PRESSURE_DFSPH
        a += dfsph_wall_hydrostatic_term(mass_of(p_b), pressure_i, rho_i, d) * grad;
#else
        a += wall_pressure_term(mass_of(p_b), pressure_i, rho_i, v_ib, d, wall.xyz) * grad;
#endif
        a += wall_viscosity_term(mass_of(p_b), rho_i, v_ib, d, r, grad, wall);
    END_FOR_EACH_NEIGHBOUR
    acceleration[i] = (float4)(a, 0.0f);
}
