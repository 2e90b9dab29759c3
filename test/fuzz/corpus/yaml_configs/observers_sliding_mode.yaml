# The sliding-mode momentum observer of Garofalo et al. (ICRA 2019), a peer
# from the literature (observer/include/cdi/observer/sliding_mode_observer.h):
# generalized super-twisting on the momentum error, r = the integral state.
# Gains by the authors' rule for the super-twisting part, T2 = 1.1 L and
# T1 = 1.5 √L, and a linear part with poles p and 2p (r/τ_e = S2/(s² + S1 s
# + S2)); L and p chosen on a tuning sweep with its own seed (777, realistic
# sensors, both arms; not the evaluation's seeds): L ∈ {1, 10} N·m/s,
# p ∈ {10, 20, 40} /s, best at 1 false alarm per hour L = 1, p = 40 (a larger
# L is slower: the sgn(e) term's chattering is noise). Its band is
# calibrated like every other's.
name: sliding_mode
kind: sliding_mode
t1: 1.5                       # [N·m^½/s^½]
t2: 1.1                       # [N·m/s]
s1: 120.0                     # [1/s]
s2: 3200.0                    # [1/s²]
friction_compensation: true
model_mass_scale: 1.03
