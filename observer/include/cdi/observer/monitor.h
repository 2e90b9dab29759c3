#pragma once
/// @file
/// The detection loop, written once (docs/theory/isolation.md; "monitor" in
/// the glossary, docs/reference/glossary.md): one detector's output on one
/// sample, through its threshold and the collision logic, to the detection.
///
///     measured x ──► ResidualDetector::Update ──► r, band scale s, statistic g
///                ──► Threshold::Band(t, q̇, s) ──► lower, upper;  Threshold::JointAlarm(t, g)
///                ──► CollisionDetector::Update ──► contact, latch, isolated link (eqs. 13–14)
///                ──► at the latch: EstimateDistalForce(q, link, r) on the detector's model
///
/// `ResidualEvaluator` is the part after the detector, for a residual that
/// was computed before (a recorded run evaluated at many thresholds: the
/// sweep, the benchmarks). `Monitor` is the whole loop, for a measured
/// sample: the closed loop, the observer process and a user's own 1 kHz loop
/// call Monitor::Update once per sample. Neither allocates, prints or blocks
/// in Update.

#include <memory>
#include <optional>

#include "cdi/model/chain_dynamics.h"
#include "cdi/observer/collision_detector.h"
#include "cdi/observer/observer_config.h"
#include "cdi/observer/residual_detector.h"
#include "cdi/observer/threshold.h"

namespace cdi::observer {

/// A detector's threshold and collision logic over its residuals: band,
/// contact, latched collision, isolated link and the force at the latch.
class ResidualEvaluator {
 public:
  /// @param threshold the band (observers) or the limit on g (GLR), as calibrated
  /// @param num_joints n, in [1, kMaxJoints]
  /// @param isolation how the latched link is refined during the contact episode
  /// @param force_model the detector's model, on which the force at the latch is estimated
  ///   (EstimateDistalForce); null: no force estimate (Detection::force_estimate stays 0). Not
  ///   owned: it must outlive the evaluator, and its workspace is used by Update.
  /// @throws std::invalid_argument as CollisionDetector's constructor does
  ResidualEvaluator(const Threshold& threshold, int num_joints, const IsolationOptions& isolation = {},
                    model::ChainDynamics* force_model = nullptr);

  /// Evaluates one sample of a detector's output; returns true on the
  /// sample a collision latches (its force estimate is then filled in).
  /// @param t sample time [s], increasing
  /// @param q measured joint positions [rad | m], size n (for the force estimate)
  /// @param qd measured joint velocities [rad/s | m/s], size n (for the band's K4|q̇|)
  /// @param r residual [N·m], size n
  /// @param band_scale the detector's per-joint band scale, size n (ResidualDetector::band_scale)
  /// @param statistic the detector's joint statistic g (ResidualDetector::statistic)
  /// @returns true on the sample a collision latches, false otherwise
  bool Update(double t, const model::JointVector& q, const model::JointVector& qd, const model::JointVector& r,
              const model::JointVector& band_scale, double statistic);

  /// The force at the distal point of `link` that explains r on the
  /// detector's model [N], world axes (EstimateDistalForce).
  /// @param q joint positions [rad | m], size n
  /// @param link the isolated link, 0-based, in [0, n)
  /// @param r residual [N·m], size n
  /// @returns F [N]
  /// @throws std::logic_error without a force model; std::out_of_range if `link` is not in [0, n)
  Eigen::Vector3d EstimateForce(const model::JointVector& q, int link, const model::JointVector& r);

  /// Clears the latched collision (an operator's RESET); contact tracking goes on.
  void ClearCollision() { logic_.Reset(); }
  /// Clears the latched collision once its contact episode has ended, so
  /// that the next episode latches again: counting false alarms on a
  /// collision-free run, each episode once.
  /// @returns true if a collision was cleared
  bool ReleaseEndedEpisode();
  /// Ignores the band until time `until` [s] (CollisionDetector::HoldOff).
  /// @param until time until which nothing can be outside the band [s]
  void HoldOff(double until) { logic_.HoldOff(until); }

  /// The band's lower edge of the last sample [N·m], size n.
  const model::JointVector& lower() const { return lower_; }
  /// The band's upper edge of the last sample [N·m], size n.
  const model::JointVector& upper() const { return upper_; }
  /// Contact, latched collision, its link, time and force.
  const Detection& detection() const { return logic_.detection(); }
  /// The threshold evaluated.
  const Threshold& threshold() const { return threshold_; }

 private:
  Threshold threshold_;
  CollisionDetector logic_;
  model::ChainDynamics* force_model_;
  model::JointVector lower_, upper_;
};

/// The whole detection loop of one detector: a measured sample in, the
/// detection out. The detector runs the model its threshold was fitted with
/// (ObserverConfig::Identified with the threshold's model parameters).
class Monitor {
 public:
  /// @param config the detector and its model's scales or parameters
  /// @param threshold its calibrated threshold; empty: the monitor computes residuals only
  ///   (a run recorded for calibration), and detection() stays empty
  /// @param nominal_arm the arm as described
  /// @param nominal_period the expected sample period [s], > 0
  /// @param isolation how the latched link is refined during the contact episode
  /// @throws std::invalid_argument as ResidualDetector's and ResidualEvaluator's constructors do
  Monitor(const ObserverConfig& config, const std::optional<Threshold>& threshold, const model::Arm& nominal_arm,
          double nominal_period, const IsolationOptions& isolation = {});

  /// Advances the detector to sample x and evaluates it.
  /// @param x the measured sample, its time after the previous sample's
  /// @returns true on the sample a collision latches, false otherwise
  /// @throws std::invalid_argument if x.time does not increase
  bool Update(const model::MeasuredState& x);
  /// Restarts the detector at sample x (r = 0: a gap in the samples, a
  /// process joining a run in progress), ignores the band for `settle` [s]
  /// from x's time while it settles, and evaluates x.
  /// @param x the first sample after the restart
  /// @param settle how long the band is ignored [s], ≥ 0
  /// @returns true on the sample a collision latches (never while held off)
  bool Restart(const model::MeasuredState& x, double settle);

  /// Clears the latched collision (an operator's RESET).
  void ClearCollision();
  /// Ignores the band until time `until` [s]; a later hold-off than one in
  /// force is kept (CollisionDetector::HoldOff).
  /// @param until time until which nothing can be outside the band [s]
  void HoldOff(double until);

  /// True if the monitor has a threshold (detects), false if it computes residuals only.
  bool evaluates() const { return evaluator_.has_value(); }
  /// The detector.
  const ResidualDetector& detector() const { return detector_; }
  /// The residual r of the last sample [N·m], size n.
  const model::JointVector& residual() const { return detector_.residual(); }
  /// The threshold's evaluator; only if evaluates().
  const ResidualEvaluator& evaluator() const { return *evaluator_; }
  /// Contact, latched collision, its link, time and force; only if evaluates().
  const Detection& detection() const { return evaluator_->detection(); }

 private:
  bool Evaluate(const model::MeasuredState& x);

  ResidualDetector detector_;
  std::unique_ptr<model::ChainDynamics> force_model_;  // stable address for evaluator_
  std::optional<ResidualEvaluator> evaluator_;
};

}  // namespace cdi::observer
