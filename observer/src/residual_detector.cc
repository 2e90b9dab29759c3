#include "cdi/observer/residual_detector.h"

namespace cdi {

ResidualDetector::ResidualDetector(const ObserverConfig& c, const ArmModel& nominal_arm, double period)
    : model_(c.Model(nominal_arm)), kind_(c.gains.kind), ones_(JointVector::Ones(nominal_arm.num_joints())) {
  if (kind_ == ObserverKind::kMomentumGlr) {
    glr_.emplace(model_, c.glr, c.friction_compensation, period);
  } else {
    observer_.emplace(model_, c.gains, c.friction_compensation, period);
  }
}

void ResidualDetector::Reset(const MeasuredState& x) {
  if (glr_) {
    glr_->Reset(x);
  } else {
    observer_->Reset(x);
  }
}

const JointVector& ResidualDetector::Update(const MeasuredState& x) {
  if (glr_) {
    glr_->Update(x);
    return glr_->estimate();
  }
  return observer_->Update(x);
}

const JointVector& ResidualDetector::residual() const {
  return glr_ ? glr_->estimate() : observer_->residual();
}

}  // namespace cdi
