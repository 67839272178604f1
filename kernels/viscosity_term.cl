// The viscous acceleration of fluid particle i from fluid neighbour j
// (boundary neighbours: wall_viscosity_term below), d = x_i - x_j, r = |d|,
// v_ij = v_i - v_j, m_j the neighbour's mass:
//   Mueller's Laplacian (thesis, Mueller et al. 2003):
//     a_v = mu / rho_i sum_j m_j (v_j - v_i) / rho_j lap W_visc
//   Monaghan's (1992) artificial viscosity:
//     a_v = -sum_j m_j Pi_ij grad W, Pi_ij = -alpha c0 mu_ij / rho_ij for
//     approaching pairs, mu_ij = h v_ij . d / (r^2 + 0.01 h^2)
//   Morris, Fox & Zhu's (1997) physical viscosity, for any kernel:
//     a_v = sum_j m_j 2 mu (d . grad W_ij) / (rho_i rho_j (r^2 + 0.01 h^2)) v_ij
//     (d . grad W < 0, so it pulls v_i towards v_j)
inline float3 viscosity_term(float3 d, float r, float3 grad, float3 v_ij, float m_j, float rho_i, float rho_j) {
#if VISCOSITY_LAPLACIAN
    return (-DYNAMIC_VISCOSITY * m_j / (rho_i * rho_j) * viscosity_laplacian(r)) * v_ij;
#elif VISCOSITY_ARTIFICIAL
    float vr = dot(v_ij, d);
    if (vr >= 0.0f) return (float3)(0.0f);
    float mu = SMOOTHING_LENGTH * vr / (r * r + 0.01f * SMOOTHING_LENGTH * SMOOTHING_LENGTH);
    float pi_ij = -ARTIFICIAL_ALPHA * SPEED_OF_SOUND * mu / (0.5f * (rho_i + rho_j));
    return (-m_j * pi_ij) * grad;
#elif VISCOSITY_MORRIS
    return (2.0f * DYNAMIC_VISCOSITY * m_j * dot(d, grad)
            / (rho_i * rho_j * (r * r + 0.01f * SMOOTHING_LENGTH * SMOOTHING_LENGTH)))
           * v_ij;
#else
    return (float3)(0.0f);
#endif
}

// The viscous acceleration of fluid particle i from boundary particle b
// (weight w_b, wall site `wall`: normal into the fluid, depth d_b behind the
// wall's surface), d = x_i - x_b. Free slip (the default): none. No slip
// (WALL_NO_SLIP): Morris, Fox & Zhu's (1997, eq. 30-31) wall term. The
// boundary particle stands for a fluid whose velocity extrapolates the
// particle's through zero at the wall, v_b = -(d_b / d_i) v_i, d_i the
// particle's distance from the wall, so v_ib = beta v_i with beta = min(1 +
// d_b / d_i, beta_max = 1.5) (their bound, for particles close to the wall);
// with rho_b = rho_i and m_b = rho_i V_b (V_b = w_b / rho0) the fluid's
// Morris term becomes
//   a_v = sum_b 2 mu V_b (d . grad W_ib) / (rho_i (r^2 + 0.01 h^2)) beta v_i
// with the fluid's physical dynamic viscosity mu (Laplacian or Morris); v_i
// is relative to the wall (a moving obstacle drags the fluid along).
inline float3 wall_viscosity_term(float w_b, float rho_i, float3 v_i, float3 d, float r, float3 grad, float4 wall) {
#if WALL_NO_SLIP
    float d_i = fmax(dot(d, wall.xyz) - wall.w, 0.0f);
    float beta = d_i > 0.0f ? fmin(1.0f + wall.w / d_i, 1.5f) : 1.5f;
    return (2.0f * DYNAMIC_VISCOSITY * w_b / REST_DENSITY * dot(d, grad)
            / (rho_i * (r * r + 0.01f * SMOOTHING_LENGTH * SMOOTHING_LENGTH)) * beta)
           * v_i;
#else
    return (float3)(0.0f);
#endif
}
