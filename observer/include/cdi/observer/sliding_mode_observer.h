#pragma once
/// @file
/// The sliding-mode momentum observer of Garofalo, Mansfeld, Jankowski and
/// Ott (ICRA 2019), a peer from the literature: a generalized super-twisting
/// algorithm on the momentum error e = p − p̂ (p = M̂(q)q̇, β of
/// momentum_observer.h), per joint,
///   dp̂/dt = β + T1 |e|^½ sgn(e) + S1 e + r,    dr/dt = T2 sgn(e) + S2 e,
/// r the estimate of τ_e. The linear part alone (T1 = T2 = 0) is linear
/// and second order: ė = τ_e − S1 e − r, ṙ = S2 e, so r/τ_e = S2/(s² + S1 s +
/// S2) (tested); the super-twisting terms make a constant τ_e converge in
/// finite time and track a disturbance whose rate stays below T2.
/// Discretization: β's impulse as the momentum observer takes it (held torque
/// exactly, the rest by the trapezoid); the correction terms by explicit
/// Euler on the error after the impulse, as the authors' 1 kHz
/// implementation does (so sgn(e) chatters at the sample rate: the
/// algorithm's own noise). Explicit Euler on the linear part is stable for
/// steps up to about 2/λ_max (λ of s² + S1 s + S2: 25 ms at the shipped
/// gains), so an interval longer than kMaxStepFraction / max(S1, √S2)
/// (1.7 ms at the shipped gains: never at 1 kHz) is integrated in N equal
/// substeps, with p and β's impulse linear across the interval (the samples
/// say nothing of their path between them). Eigen + cdi::model only.

#include "cdi/model/arm.h"
#include "cdi/model/chain_dynamics.h"
#include "cdi/model/measured_state.h"
#include "cdi/model/types.h"

namespace cdi::observer {

/// Per-joint gains of the generalized super-twisting observer.
struct SlidingModeGains {
  model::JointVector t1;  ///< [N·m^½·s^-½]: the |e|^½ term (e in N·m·s)
  model::JointVector t2;  ///< [N·m/s]: the sgn(e) rate, above any |dτ_e/dt| to be tracked
  model::JointVector s1;  ///< [1/s]
  model::JointVector s2;  ///< [1/s²]
};

class SlidingModeObserver {
 public:
  /// The longest Euler step is this fraction of 1/max(S1, √S2) [−].
  static constexpr double kMaxStepFraction = 0.2;

  /// @param model the observer's model of the arm
  /// @param gains per-joint gains, each of size n
  /// @param friction_compensation true to subtract the model's friction from the known force
  /// @throws std::invalid_argument if a gain vector's size is not n
  SlidingModeObserver(const model::Arm& model, const SlidingModeGains& gains, bool friction_compensation);

  /// Starts at sample x (r = 0).
  /// @param x the first measured sample
  void Reset(const model::MeasuredState& x);
  /// Advances to sample x; returns r [N·m].
  /// @param x the measured sample (time [s], q, q̇, motor torque; θ, θ̇ for a flexible arm), its
  ///   time after the previous sample's
  /// @returns r, size n [N·m]
  /// @throws std::invalid_argument if x.time does not increase
  const model::JointVector& Update(const model::MeasuredState& x);
  /// The residual r of the last update [N·m], size n.
  const model::JointVector& residual() const { return r_; }
  /// The observer's model of the arm.
  const model::Arm& model() const { return model_; }

 private:
  model::Arm model_;
  // The model's dynamics with their workspace (chain_dynamics.h): evaluating
  // them changes only the workspace, hence mutable.
  mutable model::ChainDynamics dynamics_;
  SlidingModeGains gains_;
  bool friction_compensation_;
  bool initialized_ = false;
  double last_time_ = 0.0;
  double max_step_ = 0.0;  // [s], kMaxStepFraction / max(S1, √S2)
  model::JointVector p_hat_, last_h_, last_p_, r_;
};

}  // namespace cdi::observer
