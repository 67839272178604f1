// One pass over the fluid for the time-step control and the instability
// watch (step_control.cl combines the groups). Per work group, partial[2 g]
// holds the largest speed, the largest acceleration, the largest
// compression rho/rho0 - 1 and the number of particles holding a non-finite
// value; partial[2 g + 1] the number of particles more than half a spacing
// outside the domain on a wall axis (ESCAPE_MIN/MAX), the kinetic energy
// sum m |v|^2 / 2 and the potential energy sum -m g.(x - GRID_MIN) of the
// group's finite particles (m = mass_of(position)). Ghosts (ids with the
// GHOST_ID bit: copies of another rank's particles) are not counted.
#define HEALTH_GROUP 64

// Two partial maxima combined (counts add up in w).
inline float4 combine_maxima(float4 a, float4 b) {
    return (float4)(fmax(a.x, b.x), fmax(a.y, b.y), fmax(a.z, b.z), a.w + b.w);
}

inline int escaped(float4 p) {
    int out = 0;
#if !PERIODIC_X
    out |= p.x < ESCAPE_MIN_X || p.x > ESCAPE_MAX_X;
#endif
#if !PERIODIC_Y
    out |= p.y < ESCAPE_MIN_Y || p.y > ESCAPE_MAX_Y;
#endif
#if DIMENSIONS == 3 && !PERIODIC_Z
    out |= p.z < ESCAPE_MIN_Z || p.z > ESCAPE_MAX_Z;
#endif
    return out;
}

// Combines the work-group's maxima m and sums s (a power-of-two `size` of
// work-items) into maxima[0] and sums[0], through the local arrays given.
void reduce_group(__local float4* maxima, __local float4* sums, float4 m, float4 s, uint size) {
    uint l = get_local_id(0);
    maxima[l] = m;
    sums[l] = s;
    barrier(CLK_LOCAL_MEM_FENCE);
    for (uint r = size / 2; r > 0; r >>= 1) {
        if (l < r) {
            maxima[l] = combine_maxima(maxima[l], maxima[l + r]);
            sums[l] += sums[l + r];
        }
        barrier(CLK_LOCAL_MEM_FENCE);
    }
}

__kernel __attribute__((reqd_work_group_size(HEALTH_GROUP, 1, 1)))
void reduce_health(__global const float4* position, __global const float4* velocity,
                   __global const float4* acceleration, __global const float* density,
                   __global const float* pressure, __global const uint* particle_id, __global float4* partial,
                   uint particle_count) {
    __local float4 maxima[HEALTH_GROUP];
    __local float4 sums[HEALTH_GROUP];
    uint i = get_global_id(0);
    uint l = get_local_id(0);
    float4 m = (float4)(0.0f);
    float4 s = (float4)(0.0f);
    if (i < particle_count && !(particle_id[i] & GHOST_ID)) {
        float4 p = position[i], v = velocity[i], a = acceleration[i];
        float rho = density[i];
        int finite = isfinite(p.x) && isfinite(p.y) && isfinite(p.z) && isfinite(v.x) && isfinite(v.y)
                     && isfinite(v.z) && isfinite(a.x) && isfinite(a.y) && isfinite(a.z) && isfinite(rho)
                     && isfinite(pressure[i]);
        m = finite ? (float4)(length(v.xyz), length(a.xyz), fmax(rho / REST_DENSITY - 1.0f, 0.0f), 0.0f)
                   : (float4)(0.0f, 0.0f, 0.0f, 1.0f);
        float3 height = p.xyz - (float3)(GRID_MIN_X, GRID_MIN_Y, GRID_MIN_Z);
        float3 g = (float3)(GRAVITY_X, GRAVITY_Y, GRAVITY_Z);
        float kinetic = 0.5f * mass_of(p) * dot(v.xyz, v.xyz);
        float potential = -mass_of(p) * dot(g, height);
        s = (float4)(escaped(p) ? 1.0f : 0.0f, finite ? kinetic : 0.0f, finite ? potential : 0.0f, 0.0f);
    }
    reduce_group(maxima, sums, m, s, HEALTH_GROUP);
    if (l == 0) {
        partial[2 * get_group_id(0)] = maxima[0];
        partial[2 * get_group_id(0) + 1] = sums[0];
    }
}
