#pragma once
/// @file
/// Every detector cdi runs behind one face: a momentum observer (first or
/// second order, momentum_observer.h), the position-based GLR
/// (momentum_glr.h), or a peer from the literature (sliding mode, Kalman),
/// built from its ObserverConfig on the nominal arm.
/// Each sample gives r, an estimate of τ_e [N·m] (the observer's residual,
/// or the GLR's θ̂), and per joint the scale its band is measured in: 1 for
/// the observers (their band is eq. 15 in N·m), the standard deviation of θ̂
/// under noise for the GLR, whose band is ±√h of it and whose alarm is the
/// joint statistic g > h (Threshold::joint_limit).

#include <variant>

#include "cdi/observer/kalman_momentum_observer.h"
#include "cdi/observer/momentum_glr.h"
#include "cdi/observer/momentum_observer.h"
#include "cdi/observer/observer_config.h"
#include "cdi/observer/sliding_mode_observer.h"

namespace cdi::observer {

class ResidualDetector {
 public:
  /// @param config the detector (its kind selects observer or GLR) and its model's scales or
  ///   parameters
  /// @param nominal_arm the arm as described; the detector's model is config.Model(nominal_arm)
  /// @param nominal_period the expected sample period [s], > 0
  /// @throws std::invalid_argument as the selected detector's constructor and ObserverConfig::Model
  ///   do
  ResidualDetector(const ObserverConfig& config, const model::Arm& nominal_arm, double nominal_period);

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
  const model::JointVector& residual() const;
  /// The joint statistic g (GLR), 0 for the observers.
  double statistic() const;
  /// Per-joint band scale (see the file comment).
  const model::JointVector& band_scale() const;
  /// True for a joint test (the GLR), false for the observers.
  bool joint_test() const { return std::holds_alternative<MomentumGlr>(algorithm_); }
  /// The detector's model of the arm.
  const model::Arm& model() const { return model_; }
  /// The detector family.
  ObserverKind kind() const { return kind_; }

 private:
  model::Arm model_;
  ObserverKind kind_;
  /// The family's algorithm: one alternative per ObserverKind family (the
  /// first- and second-order observers share MomentumObserver).
  std::variant<MomentumObserver, MomentumGlr, SlidingModeObserver, KalmanMomentumObserver> algorithm_;
  model::JointVector ones_;
};

}  // namespace cdi::observer
