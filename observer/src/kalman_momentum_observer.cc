#include "cdi/observer/kalman_momentum_observer.h"

#include <stdexcept>

#include "cdi/model/arm_dynamics.h"
#include "cdi/observer/momentum_observer.h"

namespace cdi::observer {

using model::Arm;
using model::JointMatrix;
using model::JointVector;
using model::MeasuredState;

KalmanMomentumObserver::KalmanMomentumObserver(const Arm& model, const KalmanObserverConfig& config,
                                               bool friction_compensation)
    : model_(model), dynamics_(model_), config_(config), friction_compensation_(friction_compensation) {
  if (!(config_.torque_rate_variance > 0.0) || !(config_.velocity_noise_std > 0.0)) {
    throw std::invalid_argument("KalmanMomentumObserver: expected torque_rate_variance > 0 and velocity_noise_std > 0");
  }
  const int n = model_.num_joints();
  p_ = r_ = last_h_ = nis_ = p00_ = p01_ = p11_ = JointVector::Zero(n);
}

void KalmanMomentumObserver::Reset(const MeasuredState& x) {
  const JointMatrix m = dynamics_.MassMatrix(x.q);
  p_ = m * x.qd;
  last_h_ = KnownForce(dynamics_, x, friction_compensation_);
  r_.setZero();
  nis_.setZero();
  const JointMatrix mmt = m * m.transpose();
  for (int j = 0; j < model_.num_joints(); ++j) {
    p00_[j] = mmt(j, j) * config_.velocity_noise_std * config_.velocity_noise_std;  // p known as well as measured
    p01_[j] = 0.0;
    p11_[j] = 0.0;  // no external torque at the start (the detectors' hold-off covers the start-up)
  }
  last_time_ = x.time;
  initialized_ = true;
}

const JointVector& KalmanMomentumObserver::Update(const MeasuredState& x) {
  if (!initialized_) {
    Reset(x);
    return r_;
  }
  const double dt = x.time - last_time_;
  if (!(dt > 0.0)) throw std::invalid_argument("KalmanMomentumObserver::Update: time must increase");
  const JointMatrix m = dynamics_.MassMatrix(x.q);
  const JointVector z = m * x.qd;
  const JointVector h = KnownForce(dynamics_, x, friction_compensation_);
  const JointVector impulse = KnownImpulse(model_, x, last_h_, h, dt);
  const JointMatrix mmt = m * m.transpose();
  const double sv2 = config_.velocity_noise_std * config_.velocity_noise_std;
  for (int j = 0; j < model_.num_joints(); ++j) {
    // Predict: F = [[1, Δt], [0, 1]], Q = diag(0, q Δt).
    const double pp = p_[j] + impulse[j] + dt * r_[j];
    const double a00 = p00_[j] + 2.0 * dt * p01_[j] + dt * dt * p11_[j];
    const double a01 = p01_[j] + dt * p11_[j];
    const double a11 = p11_[j] + config_.torque_rate_variance * dt;
    // Update with z_j = p_j + v_j.
    const double s = a00 + mmt(j, j) * sv2;
    const double nu = z[j] - pp;
    const double k0 = a00 / s, k1 = a01 / s;
    p_[j] = pp + k0 * nu;
    r_[j] += k1 * nu;
    p00_[j] = (1.0 - k0) * a00;
    p01_[j] = (1.0 - k0) * a01;
    p11_[j] = a11 - k1 * a01;
    nis_[j] = nu * nu / s;
  }
  last_h_ = h;
  last_time_ = x.time;
  return r_;
}

}  // namespace cdi::observer
