// Divergence-free SPH (Bender & Koschier 2015, SCA; 2017, IEEE TVCG 23(3)):
// an incompressible pressure solver, chosen by `pressure: Dfsph(...)`.
// A step (game/src/sph/pipeline.rs runs the kernels in this order):
//   at the state x_n (examine): the neighbours; compute_dfsph_factor, the
//     summed density rho_i and the factor alpha_i; the divergence solve,
//     which makes v_n divergence-free (after a step: not on the state a
//     run starts from); the non-pressure accelerations (compute_acceleration
//     compiled without its pressure terms);
//   the step (integrate): v* = v_n + dt a (dfsph_predict); the density
//     solve, which corrects v* until the density it predicts is rho0;
//     x_{n+1} = x_n + dt v* (integrate).
// Each solve is a Jacobi iteration on the stiffness kappa_i (kappa_i =
// p_i / rho_i: the pressure acceleration is -sum_j m_j (kappa_i / rho_i +
// kappa_j / rho_j) grad W_ij):
//   dfsph_begin_solve  warm start: kappa from half the last step's solve's total (the divergence
//                      solve's only where the flow compresses now)
//   dfsph_velocity     applies it:  v_i -= dt sum_j m_j (kappa_i / rho_i + kappa_j / rho_j) grad W_ij
//                                          + dt sum_b Psi_b 2 kappa_i / rho_i grad W_ib (the wall mirrored)
//   then up to MAX_ITERATIONS times:
//   dfsph_stiffness    the error e_i and the stiffness that removes it, kappa_i = e_i alpha_i / dt^2,
//                      and the group's sum of e_i / rho0
//   dfsph_velocity     applies kappa
//   dfsph_check        the mean error; the solve is done when it is within the tolerance (after
//                      at least two iterations of the density solve, Bender & Koschier 2017, Alg. 3)
//   dfsph_end_solve    keeps the solve's total stiffness per particle id for the next warm start
// The host enqueues as many iterations as the last steps needed and some
// more (sph::dfsph::budget), not always MAX_ITERATIONS.
// The iterations after the solve is done return at once: the host reads
// nothing between them. Boundary particles enter as Akinci et al.'s (2012)
// weights Psi_b (in mass_of(boundary_position)), with walls as deep as the
// support (validated): Psi_b is rho0 times the particle's lattice volume,
// scaled as the fluid's (sph::Model::volume_scale), which sums to rest
// density as the bulk does (Akinci's own Psi_b = rho0 / sum_k W_bk
// over-weights the faces of a wall of several layers, and the fluid at it
// started 10% compressed). The wall is the fluid particle's mirror image:
//   its pressure is the particle's own, extrapolated along gravity (p_b =
//   p_i + rho_i g . (x_b - x_i), Adami, Hu & Adams 2012, eq. 27), in the
//   symmetric form (Band et al. 2018): the solver applies the mirrored part
//   2 kappa_i (dfsph_velocity), compute_acceleration the hydrostatic rest
//   (dfsph_wall_hydrostatic_term);
//   its velocity is the particle's mirrored along the wall's normal n_b
//   (boundary_wall), so in the continuity rate (DENSITY_RATE) the wall sees
//   twice the particle's approach along n_b and nothing of its sliding.
// Akinci's single term (kappa_i alone, the wall at rest) could not hold the
// fluid: by a wall as deep as the support, a particle's own stiffness pushes
// it from the fluid as hard as from the wall, and its approach to the wall
// changes its summed density as little (the wall's share grows as the
// fluid's falls), so neither the push nor the error saw it. The solves
// converged on rows moving alternately (the odd and even rows at 0.06 and
// 0.01 m/s after one step of 5 ms: a mode the linearised density does not
// see) while the column fell; a 3D tank at rest stirred at 0.3-0.6 m/s at
// any dt and tolerance, a 2D one 100 particles deep boiled, and the 3D dam
// break blew up at dp = 6.3 mm (docs/VALIDATION.md section 8).

#if PRESSURE_DFSPH

// Whether the solve in flight still iterates (and the batch runs).
inline int solving(__global const StepRecord* record) {
    return step_running(record) && !record->solve_done;
}

// The density change rate the velocities make at particle i (the
// continuity equation, Monaghan 1992), the wall's velocity the particle's
// mirror image along the wall's normal n_b: D rho_i / Dt = sum_j m_j (v_i -
// v_j) . grad W_ij + sum_b 2 Psi_b ((v_i - v_b) . n_b) (n_b . grad W_ib),
// v_b the wall's own (a moving body's); `count` counts the neighbours,
// fluid and boundary.
#define DENSITY_RATE(i, p_i, v_i, rate, count)                                                                \
    FOR_EACH_FLUID_NEIGHBOUR(i, p_i, j, p_j, d, r)                                                            \
        rate += mass_of(p_j) * dot(v_i - velocity[j].xyz, kernel_grad(d, r));                                 \
        count++;                                                                                              \
    END_FOR_EACH_NEIGHBOUR                                                                                    \
    FOR_EACH_BOUNDARY_NEIGHBOUR(i, p_i, b, p_b, d, r)                                                         \
        float3 n_b = boundary_wall[b].xyz;                                                                    \
        rate += 2.0f * mass_of(p_b) * dot(v_i - WALL_VELOCITY(b), n_b) * dot(n_b, kernel_grad(d, r));         \
        count++;                                                                                              \
    END_FOR_EACH_NEIGHBOUR

// The error of particle i at the velocities of the moment (see dfsph_stiffness):
//   density solve:    e_i = max(rho_i + dt D rho_i/Dt - rho0, 0)   (the predicted density's excess;
//                     a free surface's deficit is not pulled in)
//   divergence solve: e_i = max(dt D rho_i/Dt, 0)                 (the compression the divergence
//                     makes over one step; 0 for a particle with fewer than DFSPH_MIN_NEIGHBOURS
//                     neighbours, a splash or a free surface's: sph::Model::dfsph_min_neighbours)
#define SOLVE_ERROR(i, error, dt)                                                                             \
    {                                                                                                         \
        float4 p_i = position[i];                                                                             \
        float3 v_i = velocity[i].xyz;                                                                         \
        float rate = 0.0f;                                                                                    \
        uint count = 0;                                                                                       \
        DENSITY_RATE(i, p_i, v_i, rate, count)                                                                \
        float source = divergence ? 0.0f : density[i] - REST_DENSITY;                                         \
        error = divergence && count < DFSPH_MIN_NEIGHBOURS ? 0.0f : fmax(source + (dt) * rate, 0.0f);         \
    }

// rho_i = m_i W(0) + sum_j m_j W_ij + sum_b Psi_b W_ib, and Bender &
// Koschier's (2015, eq. 8; 2017, eq. 11) factor, with the fluid's gradient
// sum F = sum_j m_j grad W_ij and the wall's B = sum_b Psi_b grad W_ib, the
// wall mirrored (its push 2 B, dfsph_velocity; the rate's M = sum_b 2 Psi_b
// (n_b . grad W_ib) n_b, DENSITY_RATE; M = 2 B by a flat wall):
//   alpha_i = rho_i / ((F + 2 B) . (F + M) + m_i sum_j m_j |grad W_ij|^2),
// the Jacobi step of kappa: the stiffness kappa_i changes the density at i
// by -dt^2 kappa_i / alpha_i. alpha_i = 0 where the denominator is under a
// hundredth of a bulk particle's (DFSPH_DENOMINATOR_FLOOR, sph::Model): a
// particle with few neighbours, or one inside a wall, where the boundary
// gradients cancel and a stiffness would fling it (SPHERIC test 2's
// obstacle sent one off at 3,500 m/s); the walls' faces in integrate hold
// it instead. The pressure of the state is that of the last density solve,
// p_i = kappa_i rho_i.
__kernel void compute_dfsph_factor(__global const float4* position, __global float* density,
                                   __global float* pressure, __global float* factor,
                                   __global const uint* particle_id, __global const float* carried_stiffness,
                                   NEIGHBOUR_SEARCH_ARGS, uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count) return;
    float4 p_i = position[i];
    float m_i = mass_of(p_i);
    float rho = m_i * kernel_w(0.0f);
    float3 fluid_grad = (float3)(0.0f);
    float3 wall_grad = (float3)(0.0f);
    float sum_square = 0.0f;
    FOR_EACH_FLUID_NEIGHBOUR(i, p_i, j, p_j, d, r)
        float3 grad = kernel_grad(d, r);
        rho += mass_of(p_j) * kernel_w(r);
        fluid_grad += mass_of(p_j) * grad;
        sum_square += m_i * mass_of(p_j) * dot(grad, grad);
    END_FOR_EACH_NEIGHBOUR
    float3 mirrored_grad = (float3)(0.0f);
    FOR_EACH_BOUNDARY_NEIGHBOUR(i, p_i, b, p_b, d, r)
        rho += mass_of(p_b) * kernel_w(r);
        float3 grad = kernel_grad(d, r);
        float3 n_b = boundary_wall[b].xyz;
        wall_grad += mass_of(p_b) * grad;
        mirrored_grad += 2.0f * mass_of(p_b) * dot(n_b, grad) * n_b;
    END_FOR_EACH_NEIGHBOUR
    float denominator = dot(fluid_grad + 2.0f * wall_grad, fluid_grad + mirrored_grad) + sum_square;
    density[i] = rho;
    factor[i] = denominator > DFSPH_DENOMINATOR_FLOOR ? rho / denominator : 0.0f;
    pressure[i] = carried_stiffness[2 * particle_id[i]] * rho;
}

// Starts a solve (`divergence`: 1 the divergence solve, 0 the density
// solve) from half the stiffness the same particle ended the last step's
// solve with (Bender & Koschier 2017's warm start): it is applied first,
// and the solve's total starts from it. Half, because a solve only adds to
// its total (its errors, and so its increments, are never negative): from
// the whole of the last total it could never come down, and any excess
// ratchets up step by step; from half, the total settles where the
// increments make up the other half.
// The divergence solve warm-starts only the particles its flow compresses
// now (their error before the warm start is over 0). Its stiffness answers
// a compression rate, not the weight of the fluid above as the density
// solve's does: where the flow no longer compresses, the last step's would
// push the fluid apart. Applied everywhere, it did: the 3D dam break at
// dp = 3 cm spread to a mean density 7% under its start by t = 0.3 s, and
// at dp = 6.3 mm particles flew off at 2e4 m/s by step 28 (BENCHMARKS.md).
__kernel void dfsph_begin_solve(__global const float4* position, __global const float4* velocity,
                                __global const float* density, __global const uint* particle_id,
                                __global const float* carried_stiffness, __global float* stiffness,
                                __global float* stiffness_total, __global StepRecord* record, uint divergence,
                                NEIGHBOUR_SEARCH_ARGS, uint particle_count) {
    uint i = get_global_id(0);
    if (i == 0) {
        record->solve_iterations = 0;
        record->solve_done = 0;
    }
    if (i >= particle_count) return;
    float error = 0.0f;
    if (divergence && step_running(record)) SOLVE_ERROR(i, error, step_dt(record))
    float kappa = divergence && error == 0.0f ? 0.0f : 0.5f * carried_stiffness[2 * particle_id[i] + divergence];
    stiffness[i] = kappa;
    stiffness_total[i] = kappa;
}

#define SOLVER_GROUP 64

// The error e_i of particle i (SOLVE_ERROR) and the stiffness that removes it:
// kappa_i = e_i alpha_i / dt^2 (Bender & Koschier 2017, eq. 12 and 9), added
// to the solve's total; each group's sum of e_i / rho0 goes to solver_partial.
__kernel __attribute__((reqd_work_group_size(SOLVER_GROUP, 1, 1)))
void dfsph_stiffness(__global const float4* position, __global const float4* velocity,
                     __global const float* density, __global const float* factor, __global float* stiffness,
                     __global float* stiffness_total, __global float* solver_partial,
                     __global const StepRecord* record, uint divergence, NEIGHBOUR_SEARCH_ARGS,
                     uint particle_count) {
    // the record is the same for the whole group: all return, or none
    if (!solving(record)) return;
    __local float sums[SOLVER_GROUP];
    uint i = get_global_id(0);
    uint l = get_local_id(0);
    float error = 0.0f;
    if (i < particle_count) {
        float dt = step_dt(record);
        SOLVE_ERROR(i, error, dt)
        float kappa = error * factor[i] / (dt * dt);
        stiffness[i] = kappa;
        stiffness_total[i] += kappa;
    }
    sums[l] = error / REST_DENSITY;
    barrier(CLK_LOCAL_MEM_FENCE);
    for (uint s = SOLVER_GROUP / 2; s > 0; s >>= 1) {
        if (l < s) sums[l] += sums[l + s];
        barrier(CLK_LOCAL_MEM_FENCE);
    }
    if (l == 0) solver_partial[get_group_id(0)] = sums[0];
}

// The pressure acceleration of the stiffness, applied to the velocity over dt.
__kernel void dfsph_velocity(__global const float4* position, __global float4* velocity,
                             __global const float* density, __global const float* stiffness,
                             __global const StepRecord* record, NEIGHBOUR_SEARCH_ARGS, uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count || !solving(record)) return;
    float4 p_i = position[i];
    float k_i = stiffness[i] / density[i];
    float3 change = (float3)(0.0f);
    FOR_EACH_FLUID_NEIGHBOUR(i, p_i, j, p_j, d, r)
        change += mass_of(p_j) * (k_i + stiffness[j] / density[j]) * kernel_grad(d, r);
    END_FOR_EACH_NEIGHBOUR
    FOR_EACH_BOUNDARY_NEIGHBOUR(i, p_i, b, p_b, d, r)
        change += 2.0f * mass_of(p_b) * k_i * kernel_grad(d, r);
    END_FOR_EACH_NEIGHBOUR
    velocity[i].xyz -= step_dt(record) * change;
}

#define CHECK_GROUP 256

// The solve's mean error, sum_i e_i / rho0 / N, from dfsph_stiffness's
// group sums; the solve is done when it is within its tolerance (after at
// least two iterations of the density solve, or all there may be), or
// unconverged after MAX_ITERATIONS. A done solve adds its iterations to
// the batch's count; an unconverged density solve fails the step
// (finish_step's watch), an unconverged divergence solve is counted.
__kernel __attribute__((reqd_work_group_size(CHECK_GROUP, 1, 1)))
void dfsph_check(__global const float* solver_partial, uint groups, __global StepRecord* record, uint divergence,
                 uint particle_count) {
    __local float sums[CHECK_GROUP];
    uint l = get_local_id(0);
    float s = 0.0f;
    // a solve that is done reads no partials (its iterations that return at once cost no sum)
    uint summed = solving(record) ? groups : 0;
    for (uint g = l; g < summed; g += CHECK_GROUP) s += solver_partial[g];
    sums[l] = s;
    barrier(CLK_LOCAL_MEM_FENCE);
    for (uint r = CHECK_GROUP / 2; r > 0; r >>= 1) {
        if (l < r) sums[l] += sums[l + r];
        barrier(CLK_LOCAL_MEM_FENCE);
    }
    if (l != 0 || !solving(record)) return;
    float error = sums[0] / (float)max(particle_count, 1u);
    uint iterations = ++record->solve_iterations;
    record->solve_error = error;
    float tolerance = divergence ? DIVERGENCE_TOLERANCE : DENSITY_TOLERANCE;
    uint least = divergence ? 1 : min(2, MAX_ITERATIONS);
    int converged = error <= tolerance && iterations >= least;
    if (!converged && iterations < MAX_ITERATIONS) return;
    record->solve_done = 1;
    if (divergence) {
        record->divergence_iterations += iterations;
        record->divergence_iterations_max = max(record->divergence_iterations_max, iterations);
        record->divergence_unconverged += !converged;
    } else {
        record->density_iterations += iterations;
        record->density_iterations_max = max(record->density_iterations_max, iterations);
        record->density_error = error;
        record->solve_failed = !converged;
    }
}

// Keeps each particle's total stiffness of the solve, by particle id (the
// sort moves particles, not ids), for the next step's warm start.
// A solve the host enqueued fewer iterations for than it needed (below
// MAX_ITERATIONS, see sph::dfsph) is marked short: finish_step fails the
// step with WATCH_SOLVER_BUDGET, and the host runs it again with them all.
__kernel void dfsph_end_solve(__global const uint* particle_id, __global const float* stiffness_total,
                              __global float* carried_stiffness, __global StepRecord* record,
                              uint divergence, uint particle_count) {
    uint i = get_global_id(0);
    if (!step_running(record)) return;
    if (i == 0 && !record->solve_done) record->solve_short = 1;
    if (i >= particle_count) return;
    carried_stiffness[2 * particle_id[i] + divergence] = stiffness_total[i];
}

// v* = v + dt a: the non-pressure accelerations (gravity, viscosity, and
// in a moving tank its frame's impulse, motion.cl), before the density
// solve corrects v*.
__kernel void dfsph_predict(__global float4* velocity, __global const float4* acceleration,
                            __global const float4* motion, __global const float4* motion_table,
                            __global const StepRecord* record, uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count || !step_running(record)) return;
    velocity[i].xyz += step_dt(record) * acceleration[i].xyz + frame_impulse(motion, motion_table, record);
}

#endif
