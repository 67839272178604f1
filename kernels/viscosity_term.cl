// The viscous acceleration of fluid particle i from fluid neighbour j
// (boundary neighbours add none, with any of these), d = x_i - x_j, r = |d|,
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
