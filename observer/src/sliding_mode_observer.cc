#include "cdi/observer/sliding_mode_observer.h"

#include <algorithm>
#include <cmath>
#include <limits>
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
  r_ = p_hat_ = last_h_ = last_p_ = JointVector::Zero(n);
  double rate = 0.0;  // the fastest of the linear part's rates [1/s]
  for (int i = 0; i < n; ++i) rate = std::max({rate, gains_.s1[i], std::sqrt(std::max(gains_.s2[i], 0.0))});
  max_step_ = rate > 0.0 ? kMaxStepFraction / rate : std::numeric_limits<double>::infinity();
}

void SlidingModeObserver::Reset(const MeasuredState& x) {
  p_hat_ = dynamics_.MassMatrix(x.q) * x.qd;
  last_p_ = p_hat_;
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
  if (dt <= max_step_) {
    for (int i = 0; i < model_.num_joints(); ++i) {
      const double e = p[i] - (p_hat_[i] + impulse[i] + dt * r_[i]);  // after the known impulse and r
      const double sgn = (e > 0.0) - (e < 0.0);
      p_hat_[i] += impulse[i] + dt * (gains_.t1[i] * std::sqrt(std::abs(e)) * sgn + gains_.s1[i] * e + r_[i]);
      r_[i] += dt * (gains_.t2[i] * sgn + gains_.s2[i] * e);
    }
  } else {  // N substeps of h, p and the impulse linear across the interval
    const int steps = static_cast<int>(std::ceil(dt / max_step_));
    const double step = dt / steps;
    for (int k = 1; k <= steps; ++k) {
      const double along = static_cast<double>(k) / steps;
      for (int i = 0; i < model_.num_joints(); ++i) {
        const double p_k = last_p_[i] + along * (p[i] - last_p_[i]), impulse_k = impulse[i] / steps;
        const double e = p_k - (p_hat_[i] + impulse_k + step * r_[i]);
        const double sgn = (e > 0.0) - (e < 0.0);
        p_hat_[i] += impulse_k + step * (gains_.t1[i] * std::sqrt(std::abs(e)) * sgn + gains_.s1[i] * e + r_[i]);
        r_[i] += step * (gains_.t2[i] * sgn + gains_.s2[i] * e);
      }
    }
  }
  last_p_ = p;
  last_h_ = h;
  last_time_ = x.time;
  return r_;
}

}  // namespace cdi::observer
