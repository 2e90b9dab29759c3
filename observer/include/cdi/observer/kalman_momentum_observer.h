#pragma once
/// @file
/// A Kalman-filter disturbance observer on the generalized momentum, the
/// peer of ext_observer's Kalman observer (Mamedov & Mikhel 2020): per
/// joint the state x = (p, τ_e) with
///   p_k = p_{k−1} + J_k + Δt τ_{e,k−1},   τ_{e,k} = τ_{e,k−1} + w_k,
/// J_k the known impulse of β (held torque exactly, the rest by the
/// trapezoid, as in momentum_observer.h), w white with variance q Δt (a
/// random walk of intensity q = `torque_rate_variance` [(N·m)²/s]), and the
/// measurement z_k = M̂(q_k) q̇_k = p_k + v_k, whose noise comes from the
/// differenced encoder velocity: Var v_j = (M̂M̂ᵀ)_jj σ_v², σ_v =
/// `velocity_noise_std` (for the realistic profile √2·8.5e-6/Δt ≈ 0.012
/// rad/s). The joints are filtered apart (the cross-covariance of v is
/// dropped). r = the filtered τ_e. Under noise alone the innovations are
/// white with the variance the filter predicts (normalized innovation
/// squared ≈ 1: tested); the trade of noise against speed is q/Var v.
/// Eigen + cdi::model only.

#include "cdi/model/arm.h"
#include "cdi/model/chain_dynamics.h"
#include "cdi/model/measured_state.h"
#include "cdi/model/types.h"

namespace cdi::observer {

struct KalmanObserverConfig {
  double torque_rate_variance = 1.0;  ///< q [(N·m)²/s]
  double velocity_noise_std = 0.012;  ///< σ_v [rad/s]
};

class KalmanMomentumObserver {
 public:
  /// @param model the observer's model of the arm (it may differ from the plant)
  /// @param config the process and measurement noise, both > 0
  /// @param friction_compensation true to subtract the model's friction from the known force
  /// @throws std::invalid_argument if a variance or standard deviation is not > 0
  KalmanMomentumObserver(const model::Arm& model, const KalmanObserverConfig& config, bool friction_compensation);

  /// Starts at sample x (r = 0).
  /// @param x the first measured sample
  void Reset(const model::MeasuredState& x);
  /// Advances to sample x; returns r [N·m].
  /// @param x the measured sample (time [s], q, q̇, motor torque; θ, θ̇ for a flexible arm), its
  ///   time after the previous sample's
  /// @returns the residual r [N·m], size n
  /// @throws std::invalid_argument if x.time does not increase
  const model::JointVector& Update(const model::MeasuredState& x);
  /// The residual r of the last update [N·m], size n.
  const model::JointVector& residual() const { return r_; }
  /// Normalized innovation squared of joint j at the last update (tests).
  /// @param j joint index, 0-based, in [0, n)
  /// @returns ν²/S of that joint [−]
  double innovation_nis(int j) const { return nis_[j]; }
  /// The observer's model of the arm.
  const model::Arm& model() const { return model_; }

 private:
  model::Arm model_;
  // The model's dynamics with their workspace (chain_dynamics.h): evaluating
  // them changes only the workspace, hence mutable.
  mutable model::ChainDynamics dynamics_;
  KalmanObserverConfig config_;
  bool friction_compensation_;
  bool initialized_ = false;
  double last_time_ = 0.0;
  model::JointVector p_, r_, last_h_, nis_;
  // Per joint covariance of (p, τ_e): P00, P01, P11.
  model::JointVector p00_, p01_, p11_;
};

}  // namespace cdi::observer
