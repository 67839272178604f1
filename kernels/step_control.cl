// The step's clock and instability watch, on the device, so that a run
// enqueues many steps without the host reading anything between them. One
// StepRecord (declared by the host, game/src/sph/step_record.rs) holds the
// simulated time, the time step, the health of the current state and the
// batch's status; the host reads it once per batch. Codes STEP_* and WATCH_*
// come from the host too.

inline int step_running(__global const StepRecord* record) {
    return record->status == STEP_RUNNING;
}

// The time step the next integrate takes: the one chosen for the current
// state, times the host's back-off after a failed step.
inline float step_dt(__global const StepRecord* record) {
    return record->next_dt * record->backoff;
}

// The clock (hi, lo) after a step of dt, a double-single sum: Knuth's
// TwoSum gives the exact rounding error of hi + dt, which the low word
// keeps (Dekker 1971), so the clock drifts by ~1e-14 s a step, not f32's
// 1e-7 s. finish_step advances the record by it, and the moving bodies are
// placed by it within the step (motion.cl's body_clock), so that a state a
// step moved and the same state searched again later (resumed, put back,
// or kept by the no-op steps after a batch stops) see the bodies at one time.
inline float2 clock_after(__global const StepRecord* record, float dt) {
    float hi = record->time_hi;
    float s = hi + dt;
    float v = s - hi;
    float low = record->time_lo + ((hi - (s - v)) + (dt - v));
    float sum = s + low;
    return (float2)(sum, low - (sum - s));
}

// The adaptive time step (Monaghan 1992; Morris, Fox & Zhu 1997),
//   dt = min(cfl h / (c0 + |v|max), 0.25 sqrt(h / |a|max), TIME_STEP_BOUND, max),
// TIME_STEP_BOUND the bounds the state does not change: the viscous 0.125 h^2
// rho0 / mu and DFSPH's 0.5 h / sqrt(|g| H) (sph::Model::time_step_bound);
// or the scene's fixed one. Twin: sph::adaptive_dt.
inline float choose_time_step(float max_speed, float max_acceleration) {
#if TIME_STEP_FIXED
    return FIXED_TIME_STEP;
#else
    float dt = CFL * SMOOTHING_LENGTH / (SPEED_OF_SOUND + max_speed);
    if (max_acceleration > 0.0f) dt = fmin(dt, 0.25f * sqrt(SMOOTHING_LENGTH / max_acceleration));
#if HAS_TIME_STEP_BOUND
    dt = fmin(dt, TIME_STEP_BOUND);
#endif
    return fmin(dt, MAX_TIME_STEP);
#endif
}

// Starts a batch: running, no steps yet, stopping at the first step that
// reaches the target time (target_hi + target_lo), with the back-off given.
__kernel void begin_batch(__global StepRecord* record, float target_hi, float target_lo, float backoff) {
    if (get_global_id(0) != 0) return;
    record->status = STEP_RUNNING;
    record->cause = WATCH_NONE;
    record->steps = 0;
    record->target_hi = target_hi;
    record->target_lo = target_lo;
    record->backoff = backoff;
    record->solve_done = 0;
    record->solve_failed = 0;
    record->solve_short = 0;
    record->density_iterations = 0;
    record->density_iterations_max = 0;
    record->divergence_iterations = 0;
    record->divergence_iterations_max = 0;
    record->divergence_unconverged = 0;
}

#define FINISH_GROUP 256

// Ends a step: combines reduce_health's partials into the record's health,
// advances the clock by the step's dt (when `advance` is set: not for the
// state a run starts from, or one put back from a snapshot), runs the
// watch (twin: sph::Watch::check) and chooses the next time step. A failed
// watch or a reached target stops the batch: the steps after it change
// nothing (integrate and the density update skip, sort_post_pass keeps
// the acceleration and the fused pass its rate, the rest recomputes the
// same state; test a_run_does_not_depend_on_how_its_steps_are_batched). A DFSPH step whose density solve did not converge
// fails (WATCH_UNCONVERGED): with the adaptive step it is retried with dt
// halved, as a step that compresses too much.
__kernel __attribute__((reqd_work_group_size(FINISH_GROUP, 1, 1)))
void finish_step(__global const float4* partial, uint groups, __global StepRecord* record, float max_compression,
                 float initial_energy, float allowed_gain, uint advance) {
    __local float4 maxima[FINISH_GROUP];
    __local float4 sums[FINISH_GROUP];
    uint l = get_local_id(0);
    float4 m = (float4)(0.0f);
    float4 s = (float4)(0.0f);
    for (uint g = l; g < groups; g += FINISH_GROUP) {
        m = combine_maxima(m, partial[2 * g]);
        s += partial[2 * g + 1];
    }
    reduce_group(maxima, sums, m, s, FINISH_GROUP);
    if (l != 0 || !step_running(record)) return;
    if (advance) {
        float dt = step_dt(record);
        float2 clock = clock_after(record, dt);
        record->time_hi = clock.x;
        record->time_lo = clock.y;
        record->last_dt = dt;
        record->steps += 1;
    }
    m = maxima[0];
    s = sums[0];
    record->max_speed = m.x;
    record->max_acceleration = m.y;
    record->max_compression = m.z;
    record->non_finite = (uint)m.w;
    record->escaped = (uint)s.x;
    record->kinetic_energy = s.y;
    record->potential_energy = s.z;
    uint cause = WATCH_NONE;
    if (m.w > 0.0f) cause = WATCH_NON_FINITE;
    else if (advance && record->solve_short) cause = WATCH_SOLVER_BUDGET;
    else if (advance && record->solve_failed) cause = WATCH_UNCONVERGED;
    else if (m.z > max_compression) cause = WATCH_DENSITY_RUNAWAY;
    else if (s.x > 0.0f) cause = WATCH_ESCAPED;
    else if (s.y + s.z - initial_energy > allowed_gain) cause = WATCH_ENERGY_GROWTH;
    if (cause != WATCH_NONE) {
        record->status = STEP_FAILED;
        record->cause = cause;
    } else if ((record->time_hi - record->target_hi) + (record->time_lo - record->target_lo) >= -1e-12f) {
        record->status = STEP_REACHED;
    }
    record->next_dt = choose_time_step(m.x, m.y);
}
