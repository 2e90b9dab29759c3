#pragma once
/// @file
/// Figures that compare cdi's discrete, Simbody-based loop with the CVODE
/// reference (reference/): plant accuracy and the observers' discretization.

#include <vector>

#include "cdi/reference/cvode_closed_loop.h"
#include "cdi/sim/closed_loop.h"

namespace cdi::sim {

/// max_k ‖q_plant(t_k) − q_ref(t_k)‖∞ [rad]; both must have the same samples.
/// @param plant the discrete run's trace
/// @param ref the CVODE reference's samples, as many as the trace's
/// @returns the largest angle difference [rad]
/// @throws std::invalid_argument if the two hold different numbers of samples
double MaxAngleDifference(const ClosedLoopTrace& plant, const reference::ReferenceResult& ref);

struct DiscretizationCheck {
  double max_difference = 0.0;  ///< max |r_discrete − r_continuous| [N·m]
  double bound = 0.0;           ///< peak|H(jω)| · Δt²/12 · max|ḧ| [N·m]
  double max_hdd = 0.0;         ///< max |ḧ| from the samples' second differences [N·m/s²]
  double peak_gain = 0.0;       ///< max_ω |H(jω)| of the observer
};

/// Runs the discrete observers of `setup` on the reference's exact samples
/// (held-torque run) and compares with the reference's continuous residuals.
/// @param setup the reference's setup (held torque), its observers those compared
/// @param ref the reference's result for that setup
/// @returns one check per observer of `setup`
std::vector<DiscretizationCheck> CompareDiscreteObservers(const reference::ReferenceSetup& setup,
                                                          const reference::ReferenceResult& ref);

}  // namespace cdi::sim
