# The sliding-mode momentum observer of Garofalo et al. (ICRA 2019), a peer
# from the literature (observer/include/cdi/observer/sliding_mode_observer.h):
# generalized super-twisting on the momentum error, r = the integral state.
# Gains by the authors' rule for the super-twisting part, T2 = 1.1 L and
# T1 = 1.5 √L with L = 10 N·m/s (a 2 N force at 0.5 m rising in 0.1 s), and
# a linear part with poles at −20 and −40 /s (r/τ_e = S2/(s² + S1 s + S2)),
# about the low-gain second-order observer's noise bandwidth. Its band is
# calibrated like every other's.
name: sliding_mode
kind: sliding_mode
t1: [4.7, 4.7]            # [N·m^½/s^½]
t2: [11.0, 11.0]          # [N·m/s]
s1: [60.0, 60.0]          # [1/s]
s2: [800.0, 800.0]        # [1/s²]
friction_compensation: true
model_mass_scale: 1.03
