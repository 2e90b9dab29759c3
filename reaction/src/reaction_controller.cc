#include "cdi/reaction/reaction_controller.h"

#include "cdi/common/config.h"
#include "cdi/model/arm_dynamics.h"

namespace cdi::reaction {

using common::ConfigNode;
using model::JointVector;
using model::MeasuredState;

const char* StrategyName(ReactionStrategy s) {
  switch (s) {
    case ReactionStrategy::kNone:
      return "none";
    case ReactionStrategy::kReflex:
      return "reflex";
    case ReactionStrategy::kStop:
      return "stop";
    case ReactionStrategy::kZeroGravity:
      return "zero_gravity";
  }
  return "?";
}

const char* ModeName(ReactionMode m) {
  switch (m) {
    case ReactionMode::kTracking:
      return "tracking";
    case ReactionMode::kReflex:
      return "reflex";
    case ReactionMode::kPostReflexHold:
      return "post_reflex_hold";
    case ReactionMode::kStop:
      return "stop";
    case ReactionMode::kZeroGravity:
      return "zero_gravity";
    case ReactionMode::kSafeStop:
      return "safe_stop";
  }
  return "?";
}

ReactionConfig LoadReactionConfig(const std::string& path, int n) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  ReactionConfig c;
  const std::string s = root.GetString("strategy", {"none", "reflex", "stop", "zero_gravity"});
  c.strategy = s == "none"     ? ReactionStrategy::kNone
               : s == "reflex" ? ReactionStrategy::kReflex
               : s == "stop"   ? ReactionStrategy::kStop
                               : ReactionStrategy::kZeroGravity;
  c.reflex_kp = root.GetVectorOrScalar("reflex_kp", n, 0.0, 1e3);
  c.hold_kp = root.GetVectorOrScalar("hold_kp", n, 0.0, 1e6);
  c.hold_kd = root.GetVectorOrScalar("hold_kd", n, 0.0, 1e4);
  c.post_reflex_retreat = root.GetDouble("post_reflex_retreat", 0.0, 1.0);
  root.Finish();
  return c;
}

ReactionController::ReactionController(const TrackingController& tracking, const ReactionConfig& config)
    : model_(tracking.model()), tracking_(tracking), config_(config) {
  resume_offset_ = JointVector::Zero(model_.num_joints());
}

void ReactionController::Reference(double t, JointVector* q, JointVector* qd) const {
  JointVector qdd;
  tracking_.trajectory().Evaluate(t - resume_time_offset_, q, qd, &qdd);
  *q += resume_offset_;
}

void ReactionController::Switch(ReactionMode to, const MeasuredState& x, SwitchCause cause) {
  last_from_ = mode_;
  mode_ = to;
  last_cause_ = cause;
  last_switch_time_ = x.time;
  ++switches_;
  q_hold_ = x.q;
  if (to == ReactionMode::kReflex) q_reflex_entry_ = x.q;
  if (to == ReactionMode::kPostReflexHold && last_from_ == ReactionMode::kReflex) {
    const JointVector escape = x.q - q_reflex_entry_;
    if (escape.norm() > 0.0) q_hold_ += config_.post_reflex_retreat * escape / escape.norm();
  }
  theta_hold_ = q_hold_;
  if (model_.flexible()) {
    const JointVector g = tracking_.dynamics().GravityTorque(q_hold_);
    for (int i = 0; i < model_.num_joints(); ++i) {
      theta_hold_[i] += g[i] / model_.flexibility(i).stiffness;
    }
  }
}

JointVector ReactionController::Hold(const MeasuredState& x) const {
  const JointVector g = tracking_.dynamics().GravityTorque(x.q);
  if (model_.flexible()) {
    return tracking_.Saturate(g + config_.hold_kp.cwiseProduct(theta_hold_ - x.theta) -
                              config_.hold_kd.cwiseProduct(x.thetad));
  }
  return tracking_.Saturate(g + config_.hold_kp.cwiseProduct(q_hold_ - x.q) - config_.hold_kd.cwiseProduct(x.qd));
}

JointVector ReactionController::ComputeWithoutObserver(const MeasuredState& x) {
  switch (mode_) {
    case ReactionMode::kTracking: {
      MeasuredState shifted = x;
      shifted.time = x.time - resume_time_offset_;
      shifted.q = x.q - resume_offset_;
      shifted.theta = x.theta - resume_offset_;
      return tracking_.Compute(shifted);
    }
    case ReactionMode::kZeroGravity:
      return tracking_.Saturate(tracking_.dynamics().GravityTorque(x.q) +
                                tracking_.dynamics().JointFrictionTorque(x.qd));
    default:
      return Hold(x);
  }
}

JointVector ReactionController::Compute(const MeasuredState& x, const ObserverView& obs) {
  if (mode_ == ReactionMode::kTracking && obs.collision) {
    switch (config_.strategy) {
      case ReactionStrategy::kReflex:
        Switch(ReactionMode::kReflex, x, SwitchCause::kCollision);
        break;
      case ReactionStrategy::kStop:
        Switch(ReactionMode::kStop, x, SwitchCause::kCollision);
        break;
      case ReactionStrategy::kZeroGravity:
        Switch(ReactionMode::kZeroGravity, x, SwitchCause::kCollision);
        break;
      case ReactionStrategy::kNone:
        break;
    }
  }
  if (mode_ == ReactionMode::kReflex) {
    const bool in_band = ((obs.r - obs.lower).array() >= 0.0).all() && ((obs.upper - obs.r).array() >= 0.0).all();
    if (in_band) {
      Switch(ReactionMode::kPostReflexHold, x, SwitchCause::kResidualInBand);
    } else {
      return tracking_.Saturate(config_.reflex_kp.cwiseProduct(obs.r - obs.r0) +
                                tracking_.dynamics().GravityTorque(x.q) +
                                tracking_.dynamics().JointFrictionTorque(x.qd));
    }
  }
  return ComputeWithoutObserver(x);
}

void ReactionController::Resume(const MeasuredState& x) {
  if (mode_ != ReactionMode::kPostReflexHold) return;
  // Continue the motion from here: same velocity profile, shifted in angle.
  resume_time_offset_ = 0.0;
  JointVector q_d, qd_d, qdd_d;
  tracking_.trajectory().Evaluate(x.time, &q_d, &qd_d, &qdd_d);
  resume_offset_ = x.q - q_d;
  Switch(ReactionMode::kTracking, x, SwitchCause::kResume);
}

void ReactionController::SafeStop(const MeasuredState& x, SwitchCause cause) {
  if (mode_ != ReactionMode::kSafeStop) Switch(ReactionMode::kSafeStop, x, cause);
}

}  // namespace cdi::reaction
