#pragma once
/// @file
/// The SUNDIALS reference: one ODE for the whole continuous-time closed loop
/// of any arm, planar or spatial:
///   arm (rigid: q, q̇; flexible: q, q̇, θ, θ̇ — the forward dynamics of the
///        arm's chain on its Pinocchio model, model/chain_dynamics.h, the
///        Spong model for flexible joints; independent of the Simbody plant),
///   tracking controller (reaction/tracking_controller.h), either continuous
///        (τ evaluated from the state at every right-hand side) or held over
///        each control period exactly as the Simbody plant holds it,
///   the scenario's external force τ_e = Jᵀ(q) F(t) (plant/scenario.h),
///   and per first- or second-order observer its continuous states (momentum_observer.h):
///        p̂ (first and second order) and z (second order), with
///        dp̂/dt = β + r, r = K1 (p − p̂) + z, ż = K2 (p − p̂) − K3 r,
///        β from the observer's model and the true state (ideal sensors).
/// Integrator: CVODE BDF with Newton iteration and a dense direct linear
/// solver — the flexible joints and the second-order observer's poles
/// (up to ~800 /s) make the system mildly stiff. rtol 1e-10, atol 1e-12 by
/// default. CVODE is stopped exactly at every force-profile breakpoint and,
/// in held mode, re-initialised at every control boundary, so no step
/// crosses a discontinuity. Every SUNDIALS return value is checked; handles
/// are owned by RAII types.

#include <memory>
#include <optional>
#include <vector>

#include "cdi/model/arm.h"
#include "cdi/observer/observer_config.h"
#include "cdi/plant/scenario.h"
#include "cdi/reaction/tracking_controller.h"

namespace cdi::reference {

struct ReferenceSetup {
  model::Arm arm;  ///< planar or spatial (a planar arm converts)
  plant::Scenario scenario;
  reaction::TrackingGains tracking;
  std::vector<observer::ObserverConfig> observers;
  double control_period = 1e-3;  ///< [s]; samples are taken at its multiples
  bool hold_torque = true;       ///< zero-order-held controller (else continuous)
  double rtol = 1e-10;
  double atol = 1e-12;
  std::optional<double> duration;  ///< [s]; empty or ≤ 0: the scenario's
};

/// The state at t_k = k·Δt (before the torque for [t_k, t_k+1) is applied).
struct ReferenceSample {
  double t = 0.0;
  model::JointVector q, qd, theta, thetad;
  model::JointVector tau;             ///< motor torque applied over the period that ended here [N·m]
  model::JointVector tau_ext;         ///< true τ_e [N·m]
  std::vector<model::JointVector> r;  ///< continuous residual per observer [N·m]
};

struct ReferenceResult {
  std::vector<ReferenceSample> samples;
  long cvode_steps = 0;
  long rhs_evaluations = 0;
};

/// Integrates the closed loop of `setup` (plant, controller, observers) with
/// CVODE for the duration, sampling at every control period.
/// @param setup the arm, scenario, gains, observers and integrator tolerances
/// @returns the samples and CVODE's step and right-hand-side counts
/// @throws std::runtime_error if a SUNDIALS call fails (its flag named)
/// @throws std::invalid_argument for an observer that is not of the first or second order
ReferenceResult RunReference(const ReferenceSetup& setup);

}  // namespace cdi::reference
