// Density (by kernel summation, or carried by the continuity equation) and
// pressure by the equation of state (equation_of_state.cl).

#if DENSITY_SUMMATION && !PRESSURE_DFSPH
// Summation: rho_i = m_i W(0) + sum_j m_j W(|x_i - x_j|) + sum_b Psi_b W(|x_i - x_b|),
// Akinci et al.'s (2012) weights Psi_b in mass_of(boundary_position).
__kernel void compute_density_pressure(__global const float4* position, __global float* density,
                                       __global float* pressure, NEIGHBOUR_SEARCH_ARGS, uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count) return;
    float4 p_i = position[i];
    float rho = mass_of(p_i) * kernel_w(0.0f);
    FOR_EACH_FLUID_NEIGHBOUR(i, p_i, j, p_j, d, r)
        rho += mass_of(p_j) * kernel_w(r);
    END_FOR_EACH_NEIGHBOUR
    FOR_EACH_BOUNDARY_NEIGHBOUR(i, p_i, b, p_b, d, r)
        rho += mass_of(p_b) * kernel_w(r);
    END_FOR_EACH_NEIGHBOUR
    density[i] = rho;
    pressure[i] = equation_of_state(rho);
}
#endif

#if DENSITY_SUMMATION
// Akinci et al.'s (2012, eq. 4-5) boundary weight Psi_b = rho0 / sum_{k in
// boundary} W_bk (itself included), written into mass_of(boundary_position); run
// once (the boundary is static), with summation density only. On a wall of
// several layers it over-weights the layers at the wall's faces (x1.33 in
// 2D with three layers), so a summation finds the first row of fluid 8%
// over rest density: that excess is what keeps splashes out of the walls
// under summation. The continuity equation keeps rho0 V_b, V_b the
// particle's lattice cell. The cells are searched as by the cell list
// whichever search the scene chose (the octant grid's cells are wider).
__kernel void compute_boundary_volume(__global float4* boundary_position, __global const uint* boundary_cell_start,
                                      uint boundary_count) {
    uint b = get_global_id(0);
    if (b >= boundary_count) return;
    float4 p_b = boundary_position[b];
    float sum = 0.0f;
    FOR_EACH_IN_CELLS(boundary_cell_start, boundary_position, p_b, k, p_k, d, r, false, SEARCH_ROWS)
        sum += kernel_w(r);
    END_FOR_EACH_IN_CELLS
    // only w is written, and the sum reads only positions
    mass_of(boundary_position[b]) = REST_DENSITY / sum;
}
#endif

#if DENSITY_CONTINUITY
// The continuity equation (Monaghan 1992), d rho_i/dt = sum_j m_j (v_i - v_j) . grad W_ij
// + sum_b w_b (v_i - v_b) . grad W_ib (v_b a moving obstacle's velocity;
// a boundary particle's w_b W_ib is its share of rho_i), plus Molteni & Colagrossi's (2009) diffusion over
// fluid neighbours
//     delta h c0 sum_j 2 (rho_ji - rho_ji^H) (x_j - x_i) . grad W_ij / (r^2 + 0.01 h^2) m_j / rho0
// where rho_ji^H = rho0 g . (x_j - x_i) / c0^2 is the hydrostatic part of the
// density difference, which is not diffused (Fourtakas et al. 2019, linearised):
// without it the diffusion drains the hydrostatic density gradient. The
// neighbour's volume is its rest volume m_j / rho0, not m_j / rho_j: in a
// splash the continuity density falls far below rho0, and such volumes made
// the explicit diffusion overshoot (a neighbour at 0.01 rho0 counted a
// hundred times): the particle's density went past its neighbours' to below
// 0, and its neighbours' then to 2 rho0 (SPHERIC test 2 at dp 0.02 m, t =
// 1.14 s). With rest volumes the diffusion number is the bulk's (0.11 at
// SPHERIC's largest step), and the diffusion keeps densities between their
// neighbours'. Boundary
// neighbours add no diffusion, no density flux through a wall: a boundary
// particle's state is the fluid particle's extrapolated along gravity
// (pressure_term.cl), whose density difference is all hydrostatic part.
inline float rate_term(float m_j, float3 v_ij, float3 grad) {
    return m_j * dot(v_ij, grad);
}

inline float diffusion_term(float m_j, float rho_i, float rho_j, float3 d, float3 grad) {
#if DENSITY_DIFFUSION
    float hydrostatic = REST_DENSITY * dot((float3)(GRAVITY_X, GRAVITY_Y, GRAVITY_Z), -d)
                        / (SPEED_OF_SOUND * SPEED_OF_SOUND) * hydrostatic_stiffening(0.5f * (rho_i + rho_j));
    return DIFFUSION_DELTA * SMOOTHING_LENGTH * SPEED_OF_SOUND * 2.0f * (rho_j - rho_i - hydrostatic) * dot(-d, grad)
           / (dot(d, d) + 0.01f * SMOOTHING_LENGTH * SMOOTHING_LENGTH) * m_j / REST_DENSITY;
#else
    return 0.0f;
#endif
}

// The carried density advanced by `rate` over the step the record says
// moved the particles here, when `advance` is set and the batch runs; never
// below m_i W(0), what summation gives a particle with no neighbour. Alone,
// the continuity equation moves rho_i as the summation would (by sum_j m_j
// dW_ij, walls at rest), so it nears that bound only as the neighbours
// leave; the diffusion, which levels rho_i with the fluid neighbours' but
// has no part at walls and free surfaces, took splash particles past it to
// below 0 (SPHERIC test 2, rho/rho0 = -0.35 at dp 0.014 m, t = 1.4 s), where
// volumes and the artificial viscosity's mean density change sign.
inline float advanced_density(float rho, float rate, float m_i, __global const StepRecord* record, uint advance) {
    return (advance && step_running(record)) ? fmax(rho + step_dt(record) * rate, m_i * kernel_w(0.0f)) : rho;
}

// The density rate of fluid particle i (`Separate`): the carried density is
// then advanced by it, new_density = density + dt d rho/dt, and the pressure
// follows. The rate of the new positions and velocities makes (v, rho) a
// symplectic Euler pair, as (v, x) already is (Hairer, Lubich & Wanner 2006,
// sec. VI.3): the density of a summation is likewise that of the end-of-step
// positions. With the rate of the old velocities (explicit Euler in rho)
// every acoustic mode grows by (omega dt)^2 / 2 per step, and a tank at
// rest heats up. The neighbours' densities are read from `density` while
// the new ones go to `new_density` (the host swaps the two), so no
// work-item reads a density another has advanced.
__kernel void compute_density_rate(__global const float4* position, __global const float4* velocity,
                                   __global const float* density, __global float* new_density,
                                   __global float* pressure, __global const StepRecord* record, uint advance,
                                   NEIGHBOUR_SEARCH_ARGS, uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count) return;
    float4 p_i = position[i];
    float3 v_i = velocity[i].xyz;
    float rho_i = density[i];
    float rate = 0.0f;
    FOR_EACH_FLUID_NEIGHBOUR(i, p_i, j, p_j, d, r)
        float3 grad = kernel_grad(d, r);
        rate += rate_term(mass_of(p_j), v_i - velocity[j].xyz, grad) + diffusion_term(mass_of(p_j), rho_i, density[j], d, grad);
    END_FOR_EACH_NEIGHBOUR
    FOR_EACH_BOUNDARY_NEIGHBOUR(i, p_i, b, p_b, d, r)
        rate += rate_term(mass_of(p_b), v_i - WALL_VELOCITY(b), kernel_grad(d, r));
    END_FOR_EACH_NEIGHBOUR
    float rho = advanced_density(rho_i, rate, mass_of(p_i), record, advance);
    new_density[i] = rho;
    pressure[i] = equation_of_state(rho);
}
#endif

#if INTERACTION_FUSED
// One pass for the density rate and the forces (`Fused`), as DualSPHysics's
// interaction kernel, sharing each pair's kernel gradient. The forces take
// the pressures sort_post_pass predicted from the carried density and the
// last step's rate, p~ = p(rho + dt d rho/dt) (the density the separate
// passes would advance to, but for the rate's change over one step, which
// damps acoustic modes by about (omega dt)^2 a step instead of letting them
// grow); the rate found here then advances the carried density as the
// separate pass does, and is kept for the next prediction.
__kernel void compute_interaction(__global const float4* position, __global const float4* velocity,
                                  __global const float* density, __global float* new_density,
                                  __global const float* predicted_pressure, __global float* pressure,
                                  __global float* density_rate, __global float4* acceleration,
                                  __global const StepRecord* record, uint advance, NEIGHBOUR_SEARCH_ARGS,
                                  uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count) return;
    float rho_i = density[i];
    if (advance && !step_running(record)) {
        // a step after its batch stopped: the rate, the pressures and the
        // acceleration (kept by sort_post_pass) stay the ones it stopped at
        new_density[i] = rho_i;
        return;
    }
    float4 p_i = position[i];
    float3 v_i = velocity[i].xyz;
    float pressure_i = predicted_pressure[i];
    float rate = 0.0f;
    float3 a = (float3)(GRAVITY_X, GRAVITY_Y, GRAVITY_Z);
    FOR_EACH_FLUID_NEIGHBOUR(i, p_i, j, p_j, d, r)
        float3 grad = kernel_grad(d, r);
        float rho_j = density[j];
        float3 v_ij = v_i - velocity[j].xyz;
        rate += rate_term(mass_of(p_j), v_ij, grad) + diffusion_term(mass_of(p_j), rho_i, rho_j, d, grad);
        a += pressure_term(mass_of(p_j), pressure_i, rho_i, predicted_pressure[j], rho_j) * grad;
        a += viscosity_term(d, r, grad, v_ij, mass_of(p_j), rho_i, rho_j);
    END_FOR_EACH_NEIGHBOUR
    FOR_EACH_BOUNDARY_NEIGHBOUR(i, p_i, b, p_b, d, r)
        float3 grad = kernel_grad(d, r);
        float4 wall = boundary_wall[b];
        float3 v_ib = v_i - WALL_VELOCITY(b);
        rate += rate_term(mass_of(p_b), v_ib, grad);
        a += wall_pressure_term(mass_of(p_b), pressure_i, rho_i, v_ib, d, wall.xyz) * grad;
        a += wall_viscosity_term(mass_of(p_b), rho_i, v_ib, d, r, grad, wall);
    END_FOR_EACH_NEIGHBOUR
    float rho = advanced_density(rho_i, rate, mass_of(p_i), record, advance);
    new_density[i] = rho;
    pressure[i] = equation_of_state(rho);
    density_rate[i] = rate;
    acceleration[i] = (float4)(a, 0.0f);
}
#endif
