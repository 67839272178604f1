// Pressure from density, the scene's equation of state.

inline float equation_of_state(float rho) {
#if EOS_LINEAR
    // Desbrun & Gascuel 1996, as in Mueller et al. 2003 and the thesis.
    return STIFFNESS * (rho - REST_DENSITY);
#elif EOS_TAIT
    // Monaghan 1994; Becker & Teschner 2007.
    float p = TAIT_B * (powr(rho / REST_DENSITY, TAIT_GAMMA) - 1.0f) + BACKGROUND_PRESSURE;
#if CLAMP_NEGATIVE_PRESSURE
    p = fmax(p, 0.0f);
#endif
    return p;
#else
#error "no equation of state chosen (EOS_LINEAR or EOS_TAIT)"
#endif
}
