// Smoothing kernels, chosen at build time. KERNEL_NORM and (for Mueller)
// the gradient and Laplacian norms are computed on the host in f64
// (game/src/sph/kernel.rs), the single source of those constants.
//   W(r)        kernel value
//   grad_w(d,r) gradient of W with respect to the first particle (d = x_i - x_j)

#if KERNEL_MUELLER
// Mueller, Charypar & Gross 2003: poly6 W = 315/(64 pi R^9) (R^2 - r^2)^3,
// spiky gradient -45/(pi R^6) (R - r)^2 d/r, support R = h.
inline float kernel_w(float r) {
    float x = SUPPORT_RADIUS * SUPPORT_RADIUS - r * r;
    return r < SUPPORT_RADIUS ? KERNEL_NORM * x * x * x : 0.0f;
}
inline float3 kernel_grad(float3 d, float r) {
    float x = SUPPORT_RADIUS - r;
    return (r < SUPPORT_RADIUS && r > 0.0f) ? (SPIKY_GRAD_NORM * x * x / r) * d : (float3)(0.0f);
}
#elif KERNEL_WENDLAND
// Wendland C2: W = a (1 - q/2)^4 (2q + 1), q = r/h, support 2h.
inline float kernel_w(float r) {
    float q = r / SMOOTHING_LENGTH;
    float t = 1.0f - 0.5f * q;
    return q < 2.0f ? KERNEL_NORM * t * t * t * t * (2.0f * q + 1.0f) : 0.0f;
}
inline float3 kernel_grad(float3 d, float r) {
    float q = r / SMOOTHING_LENGTH;
    float t = 1.0f - 0.5f * q;
    // dW/dr = -5 a q t^3 / h; grad = dW/dr d / r = -5 a t^3 / h^2 d
    return q < 2.0f ? (-5.0f * KERNEL_NORM * t * t * t / (SMOOTHING_LENGTH * SMOOTHING_LENGTH)) * d : (float3)(0.0f);
}
#elif KERNEL_CUBIC_SPLINE
// M4 cubic spline: W = a (1 - 1.5 q^2 + 0.75 q^3) for q < 1, a/4 (2 - q)^3 for q < 2.
inline float kernel_w(float r) {
    float q = r / SMOOTHING_LENGTH;
    if (q < 1.0f) return KERNEL_NORM * (1.0f - 1.5f * q * q + 0.75f * q * q * q);
    float t = 2.0f - q;
    return q < 2.0f ? 0.25f * KERNEL_NORM * t * t * t : 0.0f;
}
inline float3 kernel_grad(float3 d, float r) {
    float q = r / SMOOTHING_LENGTH;
    float dwdq;
    if (q < 1.0f) dwdq = KERNEL_NORM * (-3.0f * q + 2.25f * q * q);
    else if (q < 2.0f) { float t = 2.0f - q; dwdq = -0.75f * KERNEL_NORM * t * t; }
    else dwdq = 0.0f;
    return r > 0.0f ? (dwdq / (SMOOTHING_LENGTH * r)) * d : (float3)(0.0f);
}
#else
#error "no smoothing kernel chosen (KERNEL_MUELLER, KERNEL_WENDLAND or KERNEL_CUBIC_SPLINE)"
#endif

#if VISCOSITY_LAPLACIAN
// Mueller et al. 2003 viscosity kernel Laplacian: 45/(pi R^6) (R - r).
inline float viscosity_laplacian(float r) {
    return r < SUPPORT_RADIUS ? VISCOSITY_LAPLACIAN_NORM * (SUPPORT_RADIUS - r) : 0.0f;
}
#endif
