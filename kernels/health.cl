// One pass over the fluid for the time-step control and the instability
// watch: per work group, the largest speed, the largest acceleration, the
// largest density error |rho/rho0 - 1| and the number of non-finite values.
// The host takes the maximum over the groups (a few KB).
#define HEALTH_GROUP 64

__kernel void reduce_health(__global const float4* position, __global const float4* velocity,
                            __global const float4* acceleration, __global const float* density,
                            __global float4* partial, uint particle_count) {
    __local float4 scratch[HEALTH_GROUP];
    uint i = get_global_id(0);
    uint l = get_local_id(0);
    float4 m = (float4)(0.0f);
    if (i < particle_count && !IS_BOUNDARY(velocity[i])) {
        float4 p = position[i], v = velocity[i], a = acceleration[i];
        float rho = density[i];
        int finite = isfinite(p.x) && isfinite(p.y) && isfinite(p.z) && isfinite(v.x) && isfinite(v.y)
                     && isfinite(v.z) && isfinite(a.x) && isfinite(a.y) && isfinite(a.z) && isfinite(rho);
        m = finite ? (float4)(length(v.xyz), length(a.xyz), fabs(rho / REST_DENSITY - 1.0f), 0.0f)
                   : (float4)(0.0f, 0.0f, 0.0f, 1.0f);
    }
    scratch[l] = m;
    barrier(CLK_LOCAL_MEM_FENCE);
    for (uint s = HEALTH_GROUP / 2; s > 0; s >>= 1) {
        if (l < s) {
            float4 o = scratch[l + s];
            float4 t = scratch[l];
            scratch[l] = (float4)(fmax(t.x, o.x), fmax(t.y, o.y), fmax(t.z, o.z), t.w + o.w);
        }
        barrier(CLK_LOCAL_MEM_FENCE);
    }
    if (l == 0) partial[get_group_id(0)] = scratch[0];
}
