#include "cdi/observer/residual_detector.h"

namespace cdi::observer {

using model::Arm;
using model::JointVector;
using model::MeasuredState;

ResidualDetector::ResidualDetector(const ObserverConfig& c, const Arm& nominal_arm, double period)
    : model_(c.Model(nominal_arm)),
      kind_(c.gains.kind),
      ones_(JointVector::Ones(nominal_arm.num_joints())),
      force_dynamics_(model_) {
  switch (kind_) {
    case ObserverKind::kMomentumGlr:
      glr_.emplace(model_, c.glr, c.friction_compensation, period);
      break;
    case ObserverKind::kSlidingMode:
      sliding_.emplace(model_, c.sliding, c.friction_compensation);
      break;
    case ObserverKind::kKalman:
      kalman_.emplace(model_, c.kalman, c.friction_compensation);
      break;
    default:
      observer_.emplace(model_, c.gains, c.friction_compensation, period);
  }
}

void ResidualDetector::Reset(const MeasuredState& x) {
  if (glr_) {
    glr_->Reset(x);
  } else if (sliding_) {
    sliding_->Reset(x);
  } else if (kalman_) {
    kalman_->Reset(x);
  } else {
    observer_->Reset(x);
  }
}

const JointVector& ResidualDetector::Update(const MeasuredState& x) {
  if (glr_) {
    glr_->Update(x);
    return glr_->estimate();
  }
  if (sliding_) return sliding_->Update(x);
  if (kalman_) return kalman_->Update(x);
  return observer_->Update(x);
}

const JointVector& ResidualDetector::residual() const {
  if (glr_) return glr_->estimate();
  if (sliding_) return sliding_->residual();
  if (kalman_) return kalman_->residual();
  return observer_->residual();
}

}  // namespace cdi::observer
