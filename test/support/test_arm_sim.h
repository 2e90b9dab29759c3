#pragma once
// Shared by the detector tests: a two-link test arm and an exact closed loop
// to feed the detectors.
#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "cdi/model/arm_dynamics.h"
#include "cdi/model/arm_model.h"
#include "cdi/model/measured_state.h"

namespace cdi::test {

inline model::ArmModel TestArm(bool friction) {
  model::ArmModel a;
  a.name = "test";
  for (double l : {0.5, 0.4}) {
    model::LinkParameters p;
    p.length = l;
    p.mass = l == 0.5 ? 2.0 : 1.2;
    p.com = {l / 2, 0.0};
    p.inertia_com = p.mass * l * l / 12.0;
    if (friction) p.viscous_friction = 0.1;
    a.links.push_back(p);
  }
  return a;
}

// Exact closed loop (RK4 at 10 kHz), 1 kHz samples: gravity-compensated arm
// at rest, a step of τ_e at sample `step_at`, optional encoder noise σ. Each
// sample's tau_motor is the torque commanded at it (held over the next period).
// rise_samples > 0: τ_e rises linearly from the step's time and reaches its
// value rise_samples later (evaluated at each RK4 stage's time), then holds.
inline std::vector<model::MeasuredState> Simulate(const model::ArmModel& arm, const model::JointVector& tau_e,
                                                  long step_at, long samples, double sigma, std::uint64_t seed,
                                                  long rise_samples = 0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  model::JointVector q = (model::JointVector(2) << 0.3, 0.7).finished(), qd = model::JointVector::Zero(2);
  std::vector<model::MeasuredState> out;
  for (long k = 0; k < samples; ++k) {
    model::MeasuredState x;
    x.step = k;
    x.time = static_cast<double>(k) * 1e-3;
    x.q = q;
    for (int j = 0; j < 2 && sigma > 0; ++j) x.q[j] += sigma * noise(rng);
    x.qd = out.empty() ? qd : model::JointVector((x.q - out.back().q) / 1e-3);  // backward difference
    x.theta = x.q;
    x.thetad = x.qd;
    x.tau_motor = model::GravityTorque(arm, q);
    out.push_back(x);
    auto ext = [&](double t) -> model::JointVector {  // τ_e at time t [s]
      const double since = t - static_cast<double>(step_at) * 1e-3;
      if (since < 0.0 || (rise_samples <= 0 && k < step_at)) return model::JointVector::Zero(2);
      if (rise_samples <= 0) return tau_e;
      return std::min(since / (static_cast<double>(rise_samples) * 1e-3), 1.0) * tau_e;
    };
    for (int i = 0; i < 10; ++i) {
      const double h = 1e-4, t0 = x.time + i * h;
      auto f = [&](const model::JointVector& qq, const model::JointVector& vv, double t) {
        return model::ForwardDynamics(arm, qq, vv, x.tau_motor, ext(t));
      };
      const model::JointVector a1 = f(q, qd, t0);
      const model::JointVector a2 = f(q + h / 2 * qd, qd + h / 2 * a1, t0 + h / 2);
      const model::JointVector a3 = f(q + h / 2 * (qd + h / 2 * a1), qd + h / 2 * a2, t0 + h / 2);
      const model::JointVector a4 = f(q + h * (qd + h / 2 * a2), qd + h * a3, t0 + h);
      q += h * (qd + h / 6 * (a1 + a2 + a3));
      qd += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    }
  }
  return out;
}

// Readings of an arm at rest (no dynamics to integrate): true angles fixed,
// each encoder with white noise σ, velocities the backward
// difference. Rigid: the motor holds gravity exactly. Flexible: the motor
// angles sit where the spring holds gravity, K(θ − q) = g(q).
inline std::vector<model::MeasuredState> AtRest(const model::ArmModel& arm, long samples, double sigma,
                                                std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  const model::JointVector q = (model::JointVector(2) << 0.4, 0.8).finished();
  const model::JointVector g = model::GravityTorque(arm, q);
  model::JointVector theta = q;
  if (arm.flexible) {
    for (int j = 0; j < 2; ++j) theta[j] += g[j] / arm.flexibility[static_cast<std::size_t>(j)].stiffness;
  }
  std::vector<model::MeasuredState> out;
  for (long k = 0; k < samples; ++k) {
    model::MeasuredState x;
    x.step = k;
    x.time = static_cast<double>(k) * 1e-3;
    x.q = q;
    x.theta = theta;
    for (int j = 0; j < 2; ++j) {
      x.q[j] += noise(rng);
      if (arm.flexible) x.theta[j] += noise(rng);
    }
    if (!arm.flexible) x.theta = x.q;
    x.qd = out.empty() ? model::JointVector::Zero(2) : model::JointVector((x.q - out.back().q) / 1e-3);
    x.thetad = out.empty() ? model::JointVector::Zero(2) : model::JointVector((x.theta - out.back().theta) / 1e-3);
    x.tau_motor = g;
    x.tau_elastic = g;
    out.push_back(x);
  }
  return out;
}

// Simulate() and AtRest() give each sample the torque commanded at it (held
// over the next period); a detector's sample carries the torque over the
// period that ended there: shift by one.
inline std::vector<model::MeasuredState> WithHeldTorque(std::vector<model::MeasuredState> xs) {
  for (std::size_t k = xs.size(); k-- > 1;) xs[k].tau_motor = xs[k - 1].tau_motor;
  for (model::MeasuredState& x : xs) x.tau_elastic = x.tau_motor;
  return xs;
}

}  // namespace cdi::test
