// Obstacles that move (`motion:` in the scene; sph::bodies on the host).
// Each moving obstacle is a rigid body whose boundary particles keep their
// place in it: at every state the step examines, hash_bodies places every
// boundary particle where its body has taken its rest place by the state's
// time (body_place), the sort orders them by cell again, gather_bodies
// writes the sorted positions, wall sites (a turning body's normals
// turned) and velocities, and the boundary's cell table is rebuilt;
// move_obstacles moves the boxes integrate's backstop holds the fluid out
// of (a turning obstacle has none: its boundary particles alone hold the
// fluid). The wall terms take the fluid's velocity relative to the wall
// (WALL_VELOCITY, search.cl).
// motion[MOTION_RECORD k ...] (three float4 m0, m1, m2) describe obstacle k
// (body k + 1; body 0 is everything at rest), twin of scene::Motion:
//   (MOTION_LINEAR, start, stop, -), (velocity, -):
//       x = x0 + velocity (clamp(t, start, stop) - start)
//   (MOTION_SINUSOIDAL, start, stop, period), (axis A, phase):
//       x = x0 + axis A (sin(2 pi (min(t, stop) - start) / period + phase) - sin(phase)) for t > start
//   (MOTION_TABLE, first row, row count, -): the rows motion_table[first ..
//       first + count] (time, x, y, z), interpolated, the first row's before
//       them and the last row's after them
//   (MOTION_ROTATION, start, stop, w), (unit axis k, -), (centre c, -):
//       x = c + R(k, w (clamp(t, start, stop) - start)) (x0 - c)
//   (MOTION_SWING, start, stop, period), (unit axis k, amplitude A), (centre c, phase):
//       x = c + R(k, A (sin(2 pi (min(t, stop) - start) / period + phase) - sin(phase))) (x0 - c)
//       for t > start
//   (MOTION_SEQUENCE, first part, part count, -): the sum of the
//       translations recorded at motion[MOTION_RECORD (first ..)], after
//       every body's record
//   (MOTION_NONE, ...): at rest.
// A velocity is the one just before t (left continuous, as scene::Motion's):
// at its start a body is still at rest.
// With TANK_MOTION the whole tank moves too, as body TANK_BODY (the last
// record): the fluid is solved in the tank's frame, where each step adds
// frame_impulse to its velocities (integrate, dfsph_predict).

#if MOVING_BODIES || TANK_MOTION

// The time of the state being examined: the record's clock, or, when
// `advance` is set, the clock after the step that just moved the fluid
// there (finish_step advances the record to it after): the same float
// either way for the same state (step_control.cl's clock_after).
inline float body_clock(__global const StepRecord* record, uint advance) {
    if (advance && step_running(record)) {
        float2 clock = clock_after(record, step_dt(record));
        return clock.x + clock.y;
    }
    return record->time_hi + record->time_lo;
}

// The segment of a table holding t: the index of its later row (first + 1
// .. first + count - 1), by bisection.
inline uint table_segment(__global const float4* motion_table, uint first, uint count, float t) {
    uint lo = first + 1, hi = first + count - 1;
    while (lo < hi) {
        uint mid = (lo + hi) / 2;
        if (motion_table[mid].x < t) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

// A table's displacement (xyz) at t, and in w nothing.
inline float3 table_displacement(__global const float4* motion_table, float4 m0, float t) {
    uint first = (uint)m0.y, count = (uint)m0.z;
    if (t <= motion_table[first].x) return motion_table[first].yzw;
    if (t >= motion_table[first + count - 1].x) return motion_table[first + count - 1].yzw;
    uint k = table_segment(motion_table, first, count, t);
    float4 a = motion_table[k - 1], b = motion_table[k];
    return a.yzw + (b.yzw - a.yzw) * ((t - a.x) / (b.x - a.x));
}

inline float3 table_velocity(__global const float4* motion_table, float4 m0, float t) {
    uint first = (uint)m0.y, count = (uint)m0.z;
    if (t <= motion_table[first].x || t > motion_table[first + count - 1].x) return (float3)(0.0f);
    uint k = table_segment(motion_table, first, count, t);
    float4 a = motion_table[k - 1], b = motion_table[k];
    return (b.yzw - a.yzw) / (b.x - a.x);
}

// The law of a sinusoidal stroke and of a swing's angle (scene::Motion's
// SineLaw): A (sin(2 pi (t - start) / period + phase) - sin(phase)) from
// start on, held after stop; and its rate just before t.
inline float sine_law(float amplitude, float start, float stop, float period, float phase, float t) {
    if (t <= start) return 0.0f;
    return amplitude * (sin(2.0f * M_PI_F * (fmin(t, stop) - start) / period + phase) - sin(phase));
}

inline float sine_rate(float amplitude, float start, float stop, float period, float phase, float t) {
    if (!(t > start && t <= stop)) return 0.0f;
    float omega = 2.0f * M_PI_F / period;
    return amplitude * omega * cos(omega * (t - start) + phase);
}

// The displacement at t of the translation whose record starts at
// motion[r] (a rotation's centre's: none).
inline float3 record_displacement(__global const float4* motion, __global const float4* motion_table, uint r,
                                  float t) {
    float4 m0 = motion[r], m1 = motion[r + 1];
    if (m0.x == MOTION_LINEAR) return m1.xyz * (clamp(t, m0.y, fmax(m0.z, m0.y)) - m0.y);
    if (m0.x == MOTION_SINUSOIDAL) return m1.xyz * sine_law(1.0f, m0.y, m0.z, m0.w, m1.w, t);
    if (m0.x == MOTION_TABLE) return table_displacement(motion_table, m0, t);
    return (float3)(0.0f);
}

// The velocity at t of the translation whose record starts at motion[r].
inline float3 record_velocity(__global const float4* motion, __global const float4* motion_table, uint r, float t) {
    float4 m0 = motion[r], m1 = motion[r + 1];
    if (m0.x == MOTION_LINEAR) return (t > m0.y && t <= m0.z) ? m1.xyz : (float3)(0.0f);
    if (m0.x == MOTION_SINUSOIDAL) return m1.xyz * sine_rate(1.0f, m0.y, m0.z, m0.w, m1.w, t);
    if (m0.x == MOTION_TABLE) return table_velocity(motion_table, m0, t);
    return (float3)(0.0f);
}

// A body's translation at t: its record's, or the sum of its sequence's
// parts' (records m0.y .. m0.y + m0.z), with their velocities (`rate`).
inline float3 body_translation(__global const float4* motion, __global const float4* motion_table, uint body,
                               float t, int rate) {
    if (body == 0) return (float3)(0.0f);
    uint r = MOTION_RECORD * (body - 1);
    float4 m0 = motion[r];
    uint first = m0.x == MOTION_SEQUENCE ? (uint)m0.y : body - 1;
    uint count = m0.x == MOTION_SEQUENCE ? (uint)m0.z : 1;
    float3 sum = (float3)(0.0f);
    for (uint k = first; k < first + count; ++k) {
        sum += rate ? record_velocity(motion, motion_table, MOTION_RECORD * k, t)
                    : record_displacement(motion, motion_table, MOTION_RECORD * k, t);
    }
    return sum;
}

// A translation's displacement and velocity at t (a rotation's centre's: none).
inline float3 body_displacement(__global const float4* motion, __global const float4* motion_table, uint body,
                                float t) {
    return body_translation(motion, motion_table, body, t, 0);
}

inline float3 body_velocity(__global const float4* motion, __global const float4* motion_table, uint body, float t) {
    return body_translation(motion, motion_table, body, t, 1);
}

// v turned by `angle` about the unit vector k (Rodrigues' formula).
inline float3 rotated(float3 v, float3 k, float angle) {
    float c = cos(angle), s = sin(angle);
    return v * c + cross(k, v) * s + k * dot(k, v) * (1.0f - c);
}

// Whether the record at motion[r] turns its body (a rotation or a swing).
inline int turns(__global const float4* motion, uint r) {
    return motion[r].x == MOTION_ROTATION || motion[r].x == MOTION_SWING;
}

// The angle at t of the turning body whose record is at motion[r], 0 for any other.
inline float body_angle(__global const float4* motion, uint r, float t) {
    float4 m0 = motion[r];
    if (m0.x == MOTION_ROTATION) return m0.w * (clamp(t, m0.y, fmax(m0.z, m0.y)) - m0.y);
    if (m0.x != MOTION_SWING) return 0.0f;
    return sine_law(motion[r + 1].w, m0.y, m0.z, m0.w, motion[r + 2].w, t);
}

// The angular velocity just before t of the turning body whose record is at motion[r].
inline float body_angular_velocity(__global const float4* motion, uint r, float t) {
    float4 m0 = motion[r];
    if (m0.x == MOTION_ROTATION) return (t > m0.y && t <= m0.z) ? m0.w : 0.0f;
    return sine_rate(motion[r + 1].w, m0.y, m0.z, m0.w, motion[r + 2].w, t);
}

// Where the body's point at rest place x0 is at t.
inline float3 body_place(__global const float4* motion, __global const float4* motion_table, uint body, float t,
                         float3 x0) {
    if (body == 0) return x0;
    uint r = MOTION_RECORD * (body - 1);
    if (turns(motion, r)) {
        float3 c = motion[r + 2].xyz;
        return c + rotated(x0 - c, motion[r + 1].xyz, body_angle(motion, r, t));
    }
    return x0 + body_displacement(motion, motion_table, body, t);
}

// A direction fixed in the body (a wall's normal) at t.
inline float3 body_turn(__global const float4* motion, uint body, float t, float3 n) {
    if (body == 0) return n;
    uint r = MOTION_RECORD * (body - 1);
    return turns(motion, r) ? rotated(n, motion[r + 1].xyz, body_angle(motion, r, t)) : n;
}

// The velocity at t of the body's point that is at x then.
inline float3 body_point_velocity(__global const float4* motion, __global const float4* motion_table, uint body,
                                  float t, float3 x) {
    if (body == 0) return (float3)(0.0f);
    uint r = MOTION_RECORD * (body - 1);
    if (turns(motion, r)) {
        return body_angular_velocity(motion, r, t) * cross(motion[r + 1].xyz, x - motion[r + 2].xyz);
    }
    return body_velocity(motion, motion_table, body, t);
}

#endif

#if TANK_MOTION
// What the tank's frame adds to a fluid particle's velocity over the step
// the record runs: -(V(t + dt) - V(t)), V the tank's velocity. In a frame
// that translates with acceleration A(t) the fluid feels the body force
// -A; integrated over the step that is this change, exact for every motion
// (a table's rows, a linear motion's ends change V at once: an impulse),
// with no acceleration differentiated. The walls' hydrostatic
// extrapolations (pressure_term.cl, density.cl) keep g alone: an error of
// |A| / |g| in the pressure a wall mirrors.
inline float3 frame_impulse(__global const float4* motion, __global const float4* motion_table,
                            __global const StepRecord* record) {
    if (!step_running(record)) return (float3)(0.0f);
    float t = body_clock(record, 0);
    float later = body_clock(record, 1);
    return body_velocity(motion, motion_table, TANK_BODY, t) - body_velocity(motion, motion_table, TANK_BODY, later);
}
#else
#define frame_impulse(motion, motion_table, record) ((float3)(0.0f))
#endif

#if MOVING_BODIES

// A displaced position wrapped back into the domain along periodic axes
// (a plate sliding along one comes round again).
inline float4 wrapped(float4 p) {
#if PERIODIC_X
    p.x -= DOMAIN_SIZE_X * floor((p.x - GRID_MIN_X) / DOMAIN_SIZE_X);
#endif
#if PERIODIC_Y
    p.y -= DOMAIN_SIZE_Y * floor((p.y - GRID_MIN_Y) / DOMAIN_SIZE_Y);
#endif
#if PERIODIC_Z
    p.z -= DOMAIN_SIZE_Z * floor((p.z - GRID_MIN_Z) / DOMAIN_SIZE_Z);
#endif
    return p;
}

// The cell key of each boundary particle at its body's place, and its
// index, for the sort.
__kernel void hash_bodies(__global const float4* boundary_rest, __global const uint* boundary_body,
                          __global const float4* motion, __global const float4* motion_table,
                          __global const StepRecord* record, uint advance,
                          __global uint* boundary_cell, __global uint* boundary_index, uint boundary_count) {
    uint b = get_global_id(0);
    if (b >= boundary_count) return;
    float4 p = boundary_rest[b];
    p.xyz = body_place(motion, motion_table, boundary_body[b], body_clock(record, advance), p.xyz);
    boundary_cell[b] = cell_key(cell_of(wrapped(p)));
    boundary_index[b] = b;
}

// The boundary set in the sorted order, at its bodies' places and velocities.
__kernel void gather_bodies(__global const uint* boundary_index, __global const float4* boundary_rest,
                            __global const float4* boundary_rest_wall, __global const uint* boundary_body,
                            __global const float4* motion, __global const float4* motion_table,
                            __global const StepRecord* record, uint advance, __global float4* boundary_position, __global float4* boundary_wall,
                            __global float4* boundary_velocity, uint boundary_count) {
    uint s = get_global_id(0);
    if (s >= boundary_count) return;
    uint b = boundary_index[s];
    uint body = boundary_body[b];
    float t = body_clock(record, advance);
    float4 p = boundary_rest[b];
    p.xyz = body_place(motion, motion_table, body, t, p.xyz);
    boundary_position[s] = wrapped(p);
    float4 wall = boundary_rest_wall[b];
    boundary_wall[s] = (float4)(body_turn(motion, body, t, wall.xyz), wall.w);
    boundary_velocity[s] = (float4)(body_point_velocity(motion, motion_table, body, t, p.xyz), 0.0f);
}

// The obstacles' boxes (min, max pairs) where their bodies are; along a
// periodic axis a box stays where it was (right for one that spans the
// axis, as a sliding plate does; validated so). A turning obstacle's box
// would not stay axis-aligned: it gets an empty one (min above max), which
// integrate's backstop never holds a particle out of.

__kernel void move_obstacles(__global const float4* obstacles_rest, __global const float4* motion,
                             __global const float4* motion_table, __global const StepRecord* record,
                             uint advance, __global float4* obstacles, uint obstacle_count) {
    uint k = get_global_id(0);
    if (k >= obstacle_count) return;
    if (turns(motion, MOTION_RECORD * k)) {
        obstacles[2 * k] = (float4)(INFINITY, INFINITY, INFINITY, 0.0f);
        obstacles[2 * k + 1] = (float4)(-INFINITY, -INFINITY, -INFINITY, 0.0f);
        return;
    }
    float3 d = body_displacement(motion, motion_table, k + 1, body_clock(record, advance));
    d *= (float3)(!PERIODIC_X, !PERIODIC_Y, !PERIODIC_Z);
    obstacles[2 * k] = (float4)(obstacles_rest[2 * k].xyz + d, 0.0f);
    obstacles[2 * k + 1] = (float4)(obstacles_rest[2 * k + 1].xyz + d, 0.0f);
}

#endif
