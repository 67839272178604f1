// The pressure terms of the momentum equation, each the factor s of one
// pair's contribution s grad W_ij to the acceleration of particle i.

// Between fluid particles i and j:
//   Mueller kernel (thesis, Mueller et al. 2003):
//     a_p = -1/rho_i sum_j m_j (p_i + p_j) / (2 rho_j) grad W_spiky
//   Wendland / cubic spline (symmetric form, Monaghan 1992):
//     a_p = -sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2) grad W
inline float pressure_term(float m_j, float p_i, float rho_i, float p_j, float rho_j) {
#if KERNEL_MUELLER
    return -m_j * (p_i + p_j) / (2.0f * rho_j * rho_i);
#else
    return -m_j * (p_i / (rho_i * rho_i) + p_j / (rho_j * rho_j));
#endif
}

// The wall's pressure over fluid particle i's, p_b - p_i = rho_i g . (x_b -
// x_i) (Adami, Hu & Adams 2012, eq. 27), for d = x_i - x_b.
inline float wall_hydrostatic_pressure(float rho_i, float3 d) {
    return rho_i * dot((float3)(GRAVITY_X, GRAVITY_Y, GRAVITY_Z), -d);
}

// From boundary particle b (weight w_b) at d = x_i - x_b, for fluid
// particle i with velocity v_i relative to the wall (its obstacle may move).
//   Summation density: Akinci et al.'s (2012) term -w_b p_i / rho_i^2 grad W,
//   w_b = Psi_b (density.cl).
//   Continuity density: the boundary particle enters the same sum as the
//   fluid it stands for, its volume V_b = w_b / rho0, its density mirrored,
//   rho_b = rho_i (so m_b = rho_i V_b), and its pressure mirrored (Akinci et
//   al. 2012) and extrapolated along gravity, p_b = p_i + rho_i g . (x_b - x_i):
//   Adami, Hu & Adams's (2012, eq. 27) wall pressure for the one pair
//   (clamped at 0 with clamp_negative). In the symmetric form (pressure
//   mirroring as Band et al. 2018 write it, here with the hydrostatic term):
//     a_p = -sum_b V_b (p_i + p_b) / rho_i grad W_ib   (Mueller: / (2 rho_i))
//   so a fluid particle at rest by a wall or in a corner is held as in the
//   bulk. Akinci's own single term -sum_b Psi_b p_i / rho_i^2 grad W is about
//   half of that: with it the floor of a tank at rest pushed back too weakly
//   (121 m/s^2 net into the floor on the first row), and a continuity
//   density, which has no summation's excess at walls to answer with, let
//   the fluid through the floor and out at the corners.
//   To that pair pressure the Riemann problem between the particle and its
//   image behind the wall adds (Zhang, Hu & Adams 2017): along the wall's
//   normal n (boundary_wall, into the fluid) the particle approaches at u_n =
//   -v_i . n and its image at -u_n, so with their low-dissipation limiter
//   beta = min(3 (u_L - u_R), c0) the pair pressure is 2 P* = p_i + p_b + 2
//   beta rho_i u_n while u_n > 0: the water-hammer pressure a jet meets at an
//   impact, however stretched (and pressure-free) it is. Every boundary
//   particle of a flat wall sees the same u_n, so sliding along the wall
//   meets no resistance (taken along each pair's direction instead, the
//   boundary particles ahead pushed back harder than those behind: a
//   numerical friction that grew with speed and shrank with dp).
inline float wall_pressure_term(float w_b, float p_i, float rho_i, float3 v_i, float3 d, float3 normal) {
#if DENSITY_SUMMATION
    return -w_b * p_i / (rho_i * rho_i);
#else
    float p_b = p_i + wall_hydrostatic_pressure(rho_i, d);
#if CLAMP_NEGATIVE_PRESSURE
    p_b = fmax(p_b, 0.0f);
#endif
    float u_n = fmax(-dot(v_i, normal), 0.0f);
    float p_pair = p_i + p_b + 2.0f * fmin(6.0f * u_n, SPEED_OF_SOUND) * rho_i * u_n;
#if KERNEL_MUELLER
    return -w_b / REST_DENSITY * p_pair / (2.0f * rho_i);
#else
    return -w_b / REST_DENSITY * p_pair / rho_i;
#endif
#endif
}

// DFSPH's wall (dfsph.cl) in the symmetric form with the wall's pressure
// mirrored and extrapolated as above: -Psi_b (p_i + p_b) / rho_i^2 grad W.
// Its solver applies the mirrored 2 p_i (dfsph_velocity); this is the
// rest, the hydrostatic difference, with the other accelerations
// (compute_acceleration), for p_i the last solve's pressure: the wall's
// pressure is held at or above 0 (above a free surface it would pull the
// fluid up the wall).
inline float dfsph_wall_hydrostatic_term(float w_b, float p_i, float rho_i, float3 d) {
    return -w_b * fmax(wall_hydrostatic_pressure(rho_i, d), -p_i) / (rho_i * rho_i);
}
