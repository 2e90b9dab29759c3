#include "cdi/observer/monitor.h"

#include <stdexcept>

namespace cdi::observer {

using model::Arm;
using model::ChainDynamics;
using model::JointVector;
using model::MeasuredState;

ResidualEvaluator::ResidualEvaluator(const Threshold& threshold, int num_joints, const IsolationOptions& isolation,
                                     ChainDynamics* force_model)
    : threshold_(threshold),
      logic_(num_joints, isolation),
      force_model_(force_model),
      lower_(JointVector::Zero(num_joints)),
      upper_(JointVector::Zero(num_joints)) {}

bool ResidualEvaluator::Update(double t, const JointVector& q, const JointVector& qd, const JointVector& r,
                               const JointVector& band_scale, double statistic) {
  threshold_.Band(t, qd, band_scale, &lower_, &upper_);
  if (!logic_.Update(t, r, lower_, upper_, threshold_.JointAlarm(t, statistic), threshold_.JointBandSigmas())) {
    return false;
  }
  Detection& d = logic_.mutable_detection();
  if (force_model_ != nullptr) d.force_estimate = EstimateDistalForce(*force_model_, q, *d.collision_link, r);
  return true;
}

Eigen::Vector3d ResidualEvaluator::EstimateForce(const JointVector& q, int link, const JointVector& r) {
  if (force_model_ == nullptr) throw std::logic_error("ResidualEvaluator::EstimateForce: no force model given");
  return EstimateDistalForce(*force_model_, q, link, r);
}

bool ResidualEvaluator::ReleaseEndedEpisode() {
  const Detection& d = logic_.detection();
  if (!d.collision || d.episode_open) return false;
  logic_.Reset();
  return true;
}

namespace {

ObserverConfig FittedConfig(const ObserverConfig& config, const std::optional<Threshold>& threshold) {
  return threshold ? config.Identified(threshold->model_parameters) : config;
}

}  // namespace

Monitor::Monitor(const ObserverConfig& config, const std::optional<Threshold>& threshold, const Arm& nominal_arm,
                 double nominal_period, const IsolationOptions& isolation)
    : detector_(FittedConfig(config, threshold), nominal_arm, nominal_period) {
  if (!threshold) return;
  force_model_ = std::make_unique<ChainDynamics>(detector_.model());
  evaluator_.emplace(*threshold, nominal_arm.num_joints(), isolation, force_model_.get());
}

bool Monitor::Update(const MeasuredState& x) {
  detector_.Update(x);
  return Evaluate(x);
}

bool Monitor::Restart(const MeasuredState& x, double settle) {
  detector_.Reset(x);
  HoldOff(x.time + settle);
  return Evaluate(x);
}

bool Monitor::Evaluate(const MeasuredState& x) {
  if (!evaluator_) return false;
  return evaluator_->Update(x.time, x.q, x.qd, detector_.residual(), detector_.band_scale(), detector_.statistic());
}

void Monitor::ClearCollision() {
  if (evaluator_) evaluator_->ClearCollision();
}

void Monitor::HoldOff(double until) {
  if (evaluator_) evaluator_->HoldOff(until);
}

}  // namespace cdi::observer
