#include "cdi/observer/momentum_observer.h"

#include <cmath>
#include <complex>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

#include "cdi/model/arm_dynamics.h"

namespace cdi::observer {

using model::Arm;
using model::ChainDynamics;
using model::JointVector;
using model::MeasuredState;

MomentumObserver::MomentumObserver(const Arm& model, const ObserverGains& gains, bool friction_compensation,
                                   double nominal_period)
    : model_(model),
      dynamics_(model_),
      gains_(gains),
      friction_compensation_(friction_compensation),
      nominal_period_(nominal_period) {
  const int n = model_.num_joints();
  if (gains_.k1.size() != n || gains_.k2.size() != n || gains_.k3.size() != n) {
    throw std::invalid_argument("MomentumObserver: expected " + std::to_string(n) + " gains per parameter");
  }
  phi_.resize(static_cast<std::size_t>(4 * n));
  gamma_.resize(static_cast<std::size_t>(2 * n));
  Discretize(nominal_period_);
  r_ = e_ = z_ = JointVector::Zero(n);
}

void MomentumObserver::Discretize(double dt) {
  for (int i = 0; i < model_.num_joints(); ++i) {
    const double k1 = gains_.k1[i], k2 = gains_.k2[i], k3 = gains_.k3[i];
    // Augmented [[A, B], [0, 0]]·Δt: its exponential holds Φ and Γ.
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    m(0, 0) = -k1;
    m(0, 1) = -1.0;
    m(1, 0) = k2 - k3 * k1;
    m(1, 1) = -k3;
    m(0, 2) = 1.0;
    const Eigen::Matrix3d ex = (m * dt).exp();
    const auto j = static_cast<std::size_t>(i);
    phi_[4 * j + 0] = ex(0, 0);
    phi_[4 * j + 1] = ex(0, 1);
    phi_[4 * j + 2] = ex(1, 0);
    phi_[4 * j + 3] = ex(1, 1);
    gamma_[2 * j + 0] = ex(0, 2);
    gamma_[2 * j + 1] = ex(1, 2);
  }
  dt_ = dt;
}

JointVector MomentumObserver::Momentum(const MeasuredState& x) const { return dynamics_.MassMatrix(x.q) * x.qd; }

JointVector KnownForce(ChainDynamics& dynamics, const MeasuredState& x, bool friction_compensation) {
  JointVector h = dynamics.CoriolisTransposeTimesVelocity(x.q, x.qd) - dynamics.GravityTorque(x.q);
  if (friction_compensation) h -= dynamics.JointFrictionTorque(x.qd);
  if (dynamics.chain().flexible) h += dynamics.TransmissionTorque(x.q, x.qd, x.theta, x.thetad);
  return h;
}

JointVector MomentumObserver::KnownForce(const MeasuredState& x) const {
  return cdi::observer::KnownForce(dynamics_, x, friction_compensation_);
}

void MomentumObserver::Reset(const MeasuredState& x) {
  const int n = model_.num_joints();
  last_p_ = Momentum(x);
  last_h_ = KnownForce(x);
  e_ = z_ = r_ = JointVector::Zero(n);
  last_time_ = x.time;
  initialized_ = true;
}

const JointVector& MomentumObserver::Update(const MeasuredState& x) {
  if (!initialized_) {
    Reset(x);
    return r_;
  }
  const double dt = x.time - last_time_;
  if (!(dt > 0.0)) throw std::invalid_argument("MomentumObserver::Update: time must increase");
  if (std::abs(dt - dt_) > 1e-12 * dt) Discretize(dt);
  const JointVector p = Momentum(x);
  const JointVector h = KnownForce(x);
  // Held motor torque acts on the links only for a rigid arm.
  const JointVector impulse = KnownImpulse(model_, x, last_h_, h, dt);
  const JointVector u = (p - last_p_ - impulse) / dt;
  for (int i = 0; i < model_.num_joints(); ++i) {
    const auto j = static_cast<std::size_t>(i);
    const double e = phi_[4 * j] * e_[i] + phi_[4 * j + 1] * z_[i] + gamma_[2 * j] * u[i];
    const double z = phi_[4 * j + 2] * e_[i] + phi_[4 * j + 3] * z_[i] + gamma_[2 * j + 1] * u[i];
    e_[i] = e;
    z_[i] = z;
    r_[i] = gains_.k1[i] * e + z;
  }
  last_p_ = p;
  last_h_ = h;
  last_time_ = x.time;
  return r_;
}

double ContinuousStepResponse(double k1, double k2, double k3, double t) {
  // r(s) = (K1 s + K2) / (s (s² + a s + K2)), a = K1 + K3; first order when K2 = 0.
  if (k2 == 0.0) return k1 / (k1 + k3) * (1.0 - std::exp(-(k1 + k3) * t));  // first order
  using C = std::complex<double>;
  const double a = k1 + k3;
  const C disc = std::sqrt(C(a * a - 4.0 * k2, 0.0));
  const C s1 = 0.5 * (-a + disc), s2 = 0.5 * (-a - disc);
  if (std::abs(s1 - s2) < 1e-9 * (std::abs(s1) + 1.0)) {
    // Double pole s0: residues by the derivative formula.
    const C s0 = s1;
    // r = 1 + c1 e^{s0 t} + c2 t e^{s0 t}; from r(0) = 0 and ṙ(0) = K1.
    const C c1 = -1.0;
    const C c2 = C(k1, 0.0) + s0;  // ṙ(0) = c1 s0 + c2 = K1
    return std::real(1.0 + c1 * std::exp(s0 * t) + c2 * t * std::exp(s0 * t));
  }
  // Partial fractions at s1, s2 (the pole at 0 gives 1).
  const C res1 = (k1 * s1 + k2) / (s1 * (s1 - s2));
  const C res2 = (k1 * s2 + k2) / (s2 * (s2 - s1));
  return std::real(1.0 + res1 * std::exp(s1 * t) + res2 * std::exp(s2 * t));
}

}  // namespace cdi::observer
