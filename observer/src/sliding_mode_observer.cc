#include "cdi/observer/sliding_mode_observer.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "cdi/model/arm_dynamics.h"
#include "cdi/observer/momentum_observer.h"

namespace cdi::observer {

using model::Arm;
using model::JointVector;
using model::MeasuredState;

SlidingModeObserver::SlidingModeObserver(const Arm& model, const SlidingModeGains& gains, bool friction_compensation)
    : model_(model), dynamics_(model_), gains_(gains), friction_compensation_(friction_compensation) {
  const int n = model_.num_joints();
  if (gains_.t1.size() != n || gains_.t2.size() != n || gains_.s1.size() != n || gains_.s2.size() != n) {
    throw std::invalid_argument("SlidingModeObserver: expected " + std::to_string(n) + " gains per parameter");
  }
  r_ = p_hat_ = last_h_ = JointVector::Zero(n);
}

void SlidingModeObserver::Reset(const MeasuredState& x) {
  p_hat_ = dynamics_.MassMatrix(x.q) * x.qd;
  last_h_ = KnownForce(dynamics_, x, friction_compensation_);
  r_.setZero();
  last_time_ = x.time;
  initialized_ = true;
}

const JointVector& SlidingModeObserver::Update(const MeasuredState& x) {
  if (!initialized_) {
    Reset(x);
    return r_;
  }
  const double dt = x.time - last_time_;
  if (!(dt > 0.0)) throw std::invalid_argument("SlidingModeObserver::Update: time must increase");
  const JointVector p = dynamics_.MassMatrix(x.q) * x.qd;
  const JointVector h = KnownForce(dynamics_, x, friction_compensation_);
  const JointVector impulse = KnownImpulse(model_, x, last_h_, h, dt);
  for (int i = 0; i < model_.num_joints(); ++i) {
    const double e = p[i] - (p_hat_[i] + impulse[i] + dt * r_[i]);  // after the known impulse and r
    const double sgn = (e > 0.0) - (e < 0.0);
    p_hat_[i] += impulse[i] + dt * (gains_.t1[i] * std::sqrt(std::abs(e)) * sgn + gains_.s1[i] * e + r_[i]);
    r_[i] += dt * (gains_.t2[i] * sgn + gains_.s2[i] * e);
  }
  last_h_ = h;
  last_time_ = x.time;
  return r_;
}

}  // namespace cdi::observer
