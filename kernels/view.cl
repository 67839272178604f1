// The fluid as the renderer draws it: per particle its position (xyz) and
// one quantity (w): the speed |v|, the density or the pressure (`field`,
// VIEW_SPEED, VIEW_DENSITY or VIEW_PRESSURE), the vertex layout of
// engine::render::Particles, so that a frame copies one buffer from the
// device and uploads it as it is.
__kernel void pack_view(__global const float4* position, __global const float4* velocity,
                        __global const float* density, __global const float* pressure, __global float4* view,
                        uint field, uint particle_count) {
    uint i = get_global_id(0);
    if (i >= particle_count) return;
    float value = field == VIEW_SPEED ? length(velocity[i].xyz) : field == VIEW_DENSITY ? density[i] : pressure[i];
    view[i] = (float4)(position[i].xyz, value);
}
