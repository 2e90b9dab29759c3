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
/// algorithm's own noise). Eigen + cdi::model only.

#include "cdi/model/arm_model.h"
#include "cdi/model/chain_dynamics.h"
#include "cdi/model/measured_state.h"
#include "cdi/model/types.h"

namespace cdi {

/// Per-joint gains of the generalized super-twisting observer.
struct SlidingModeGains {
  JointVector t1;  ///< [N·m^½·s^-½]: the |e|^½ term (e in N·m·s)
  JointVector t2;  ///< [N·m/s]: the sgn(e) rate, above any |dτ_e/dt| to be tracked
  JointVector s1;  ///< [1/s]
  JointVector s2;  ///< [1/s²]
};

class SlidingModeObserver {
 public:
  SlidingModeObserver(const ArmModel& model, const SlidingModeGains& gains, bool friction_compensation);

  void Reset(const MeasuredState& x);
  /// Advances to sample x; returns r [N·m].
  const JointVector& Update(const MeasuredState& x);
  const JointVector& residual() const { return r_; }
  const ArmModel& model() const { return model_; }

 private:
  ArmModel model_;
  // The model's dynamics with their workspace (chain_dynamics.h): evaluating
  // them changes only the workspace, hence mutable.
  mutable ChainDynamics dynamics_;
  SlidingModeGains gains_;
  bool friction_compensation_;
  bool initialized_ = false;
  double last_time_ = 0.0;
  JointVector p_hat_, last_h_, r_;
};

}  // namespace cdi
