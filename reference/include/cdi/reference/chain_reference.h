#pragma once
/// @file
/// The SUNDIALS reference for any serial chain: the continuous-time loop of
/// arm, controller, external force and a momentum observer as one ODE,
/// integrated by CVODE (BDF, Newton, dense direct solver; every return
/// value checked), on the Pinocchio model (model/chain_dynamics.h):
///   rigid:     M q̈ + C q̇ + g + τ_f = τ + τ_e
///   flexible:  the Spong model of serial_chain.h (link and rotor states)
///   τ_e = Jᵀ(q) F(t) for each point force on its link,
///   controller (continuous): rigid, computed torque on the chain,
///     τ = M(q)(q̈_d + Kp e + Kd ė) + C q̇ + g + τ_f;  flexible, motor PD
///     with gravity feed-forward, θ_d = q_d + K⁻¹ g(q_d),
///     τ = g(q_d) + Kp_m (θ_d − θ) + Kd_m (q̇_d − θ̇),
///   observer (second order, the paper's eqs. 9–12, exact model, ideal
///     sensors): p = M(q) q̇, dp̂/dt = β + r, r = K1 (p − p̂) + z,
///     ż = K2 (p − p̂) − K3 r, with β = τ + Cᵀq̇ − g − τ_f (rigid) or
///     K(θ − q) + D(θ̇ − q̇) + Cᵀq̇ − g − τ_f (flexible, link side).
/// With the exact model r is the response of r/τ_e = (K1 s + K2)/(s² +
/// (K1 + K3) s + K2) to τ_e alone: zero in free motion, τ_e once it settles.
/// CVODE is stopped at every force-profile breakpoint and re-initialised.

#include <vector>

#include "cdi/model/serial_chain.h"
#include "cdi/model/trajectory.h"
#include "cdi/model/types.h"
#include "cdi/plant/simbody_chain.h"

namespace cdi::reference {

struct ChainReferenceSetup {
  model::SerialChain chain;
  model::Trajectory trajectory;  ///< q_d(t), n joints; the arm starts on it
  std::vector<plant::ChainForce> forces;
  model::JointVector kp, kd;              ///< rigid computed torque [1/s², 1/s]
  model::JointVector motor_kp, motor_kd;  ///< flexible motor PD [N·m/rad, N·m·s/rad]
  model::JointVector k1, k2, k3;          ///< observer gains [1/s, 1/s², 1/s]
  double duration = 1.0;                  ///< [s]
  double sample_period = 1e-3;            ///< samples at its multiples [s]
  double rtol = 1e-10;
  double atol = 1e-12;
};

struct ChainReferenceSample {
  double t = 0.0;  ///< [s]
  model::JointVector q, qd, theta, thetad;
  model::JointVector tau_ext;  ///< true τ_e [N·m]
  model::JointVector r;        ///< the observer's residual [N·m]
};

struct ChainReferenceResult {
  std::vector<ChainReferenceSample> samples;
  long cvode_steps = 0;
};

/// Integrates the loop from the trajectory's start (flexible: motors where
/// the springs carry C q̇ + g + τ_f at q̈ = 0) for `duration`.
/// @throws std::invalid_argument on gains or a trajectory of the wrong size
/// @throws std::runtime_error if CVODE fails (its flag named)
/// @param setup the chain, trajectory, gains, observer and integrator tolerances
/// @returns the samples at every control period and CVODE's step count
ChainReferenceResult RunChainReference(const ChainReferenceSetup& setup);

}  // namespace cdi::reference
