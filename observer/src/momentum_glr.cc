#include "cdi/observer/momentum_glr.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "cdi/model/arm_dynamics.h"
#include "cdi/observer/momentum_observer.h"

namespace cdi::observer {

using model::Arm;
using model::ChainJoint;
using model::JointMatrix;
using model::JointVector;
using model::MeasuredState;

MomentumGlr::MomentumGlr(const Arm& model, const MomentumGlrConfig& config, bool friction_compensation,
                         double nominal_period)
    : model_(model),
      dynamics_(model_),
      config_(config),
      friction_compensation_(friction_compensation),
      dt_(nominal_period) {
  if (config_.windows.empty() || config_.baseline < 3 || !(config_.noise_std > 0.0)) {
    throw std::invalid_argument("MomentumGlr: expected windows, baseline >= 3 and noise_std > 0");
  }
  for (std::size_t i = 0; i < config_.windows.size(); ++i) {
    if (config_.windows[i] < 1 || (i > 0 && config_.windows[i] <= config_.windows[i - 1])) {
      throw std::invalid_argument("MomentumGlr: windows must be increasing and >= 1 sample");
    }
  }
  // Weights of θ̂ for each window: row 4 of (XᵀX)⁻¹Xᵀ, X = [1, τ, τ², s].
  for (int w : config_.windows) {
    const int n = config_.baseline + w;
    Eigen::MatrixXd x(n, 4);
    for (int m = 0; m < n; ++m) {
      const double tau = (m - (n - 1)) * dt_;                    // 0 at the newest sample
      const double tc = (config_.baseline - 1 - (n - 1)) * dt_;  // the last baseline sample
      x(m, 0) = 1.0;
      x(m, 1) = tau / dt_;  // in samples: keeps XᵀX well conditioned
      x(m, 2) = (tau / dt_) * (tau / dt_);
      x(m, 3) = tau > tc ? 0.5 * (tau - tc) * (tau - tc) : 0.0;
    }
    const Eigen::MatrixXd xtx = x.transpose() * x;
    const Eigen::Vector4d e3(0, 0, 0, 1);
    const Eigen::VectorXd w_vec = x * xtx.ldlt().solve(e3);
    weights_.emplace_back(w_vec.data(), w_vec.data() + n);
    norm2_.push_back(w_vec.squaredNorm());
  }
  if (config_.velocity_window < 1) throw std::invalid_argument("MomentumGlr: velocity_window must be >= 1");
  if (config_.velocity_order != 1 && config_.velocity_order != 2) {
    throw std::invalid_argument("MomentumGlr: velocity_order must be 1 or 2");
  }
  // The velocity stencil: v_l = Σ_s a_s q_{l−s} (see Known()).
  std::vector<double> a;
  const int mw = config_.velocity_window;
  if (mw == 1) {
    a = {1.0 / dt_, -1.0 / dt_};  // the sensor's backward difference
  } else if (config_.velocity_order == 1) {
    a.assign(static_cast<std::size_t>(mw + 1), 0.0);
    a.front() = 1.0 / (mw * dt_);
    a.back() = -1.0 / (mw * dt_);
  } else {
    a.assign(static_cast<std::size_t>(2 * mw + 1), 0.0);
    a[0] = 3.0 / (2.0 * mw * dt_);
    a[static_cast<std::size_t>(mw)] = -4.0 / (2.0 * mw * dt_);
    a.back() = 1.0 / (2.0 * mw * dt_);
  }
  const int span = static_cast<int>(a.size()) - 1;
  for (double v : a) stencil_norm2_ += v * v;
  // Per window: c_l, the weight of β at sample l in θ̂ (θ̂ ∋ −Σ c_l h_l: the
  // twice-integrated unit impulse, D_m = −(m − l)Δt² for m > l, −Δt²/4 at
  // m = l, linear before the window and so annihilated by w), and e = c ⋆ a,
  // the weight of an angle's noise through the velocity of β.
  for (const std::vector<double>& w : weights_) {
    const int n = static_cast<int>(w.size());
    std::vector<double> c(static_cast<std::size_t>(n), 0.0);
    for (int l = 0; l < n; ++l) {
      double sum = 0.25 * w[static_cast<std::size_t>(l)];
      for (int m = l + 1; m < n; ++m) sum += w[static_cast<std::size_t>(m)] * (m - l);
      c[static_cast<std::size_t>(l)] = dt_ * dt_ * sum;
    }
    NoiseSums ns;
    for (int i = -span; i < n; ++i) {  // noise sample i (window positions 0..n−1)
      double e = 0.0;
      for (int t = 0; t <= span; ++t) {
        if (i + t >= 0 && i + t < n) e += a[static_cast<std::size_t>(t)] * c[static_cast<std::size_t>(i + t)];
      }
      const double ci = i >= 0 ? c[static_cast<std::size_t>(i)] : 0.0,
                   wi = i >= 0 ? w[static_cast<std::size_t>(i)] : 0.0;
      ns.we += wi * e;
      ns.wc += wi * ci;
      ns.ee += e * e;
      ns.ec += e * ci;
      ns.cc += ci * ci;
    }
    noise_sums_.push_back(ns);
  }
  ring_.resize(static_cast<std::size_t>(config_.baseline + config_.windows.back()));
  slope_ring_.resize(ring_.size());
  q_hist_.resize(static_cast<std::size_t>(config_.velocity_order * config_.velocity_window + 1));
  theta_hist_.resize(q_hist_.size());
  const int nj = model_.num_joints();
  stiffness_ = damping_ = JointVector::Zero(nj);
  for (int j = 0; j < nj && model_.flexible(); ++j) {
    stiffness_[j] = model_.flexibility(j).stiffness;
    damping_[j] = model_.flexibility(j).damping;
  }
  theta_ = d_ = i1_ = JointVector::Zero(nj);
  std_ = JointVector::Constant(nj, std::numeric_limits<double>::infinity());
}

JointVector MomentumGlr::Known(const MeasuredState& x) {
  q_hist_[q_head_] = x.q;
  theta_hist_[q_head_] = x.theta;
  q_head_ = (q_head_ + 1) % q_hist_.size();
  if (q_filled_ < q_hist_.size()) ++q_filled_;
  if (config_.velocity_window == 1 || q_filled_ < q_hist_.size()) {
    velocity_used_ = x.qd;
    return cdi::observer::KnownForce(dynamics_, x, friction_compensation_);
  }
  const std::size_t size = q_hist_.size(), m = static_cast<std::size_t>(config_.velocity_window);
  const std::size_t oldest = q_head_;  // written velocity_order·m samples ago
  const double span = static_cast<double>(m) * dt_;
  MeasuredState s = x;
  if (config_.velocity_order == 1) {
    s.qd = (x.q - q_hist_[oldest]) / span;
    s.thetad = model_.flexible() ? JointVector((x.theta - theta_hist_[oldest]) / span) : s.qd;
  } else {
    const std::size_t mid = (oldest + m) % size;  // m samples ago
    s.qd = (3.0 * x.q - 4.0 * q_hist_[mid] + q_hist_[oldest]) / (2.0 * span);
    s.thetad = model_.flexible()
                   ? JointVector((3.0 * x.theta - 4.0 * theta_hist_[mid] + theta_hist_[oldest]) / (2.0 * span))
                   : s.qd;
  }
  velocity_used_ = s.qd;
  return cdi::observer::KnownForce(dynamics_, s, friction_compensation_);
}

JointVector MomentumGlr::NoiseGain() const {
  // ∂h/∂v per joint: the friction's slope at the velocity β used (with
  // compensation) and the transmission damping (flexible).
  const int n = model_.num_joints();
  JointVector g = JointVector::Zero(n);
  for (int j = 0; j < n; ++j) {
    const ChainJoint& l = model_.chain.joints[static_cast<std::size_t>(j)];
    if (friction_compensation_) {
      const double t = std::tanh(velocity_used_[j] / model_.chain.coulomb_smoothing_velocity);
      g[j] = l.viscous_friction + l.coulomb_friction / model_.chain.coulomb_smoothing_velocity * (1.0 - t * t);
    }
  }
  return g + damping_;
}

void MomentumGlr::Reset(const MeasuredState& x) {
  const int n = model_.num_joints();
  last_q_ = x.q;
  last_m_ = dynamics_.MassMatrix(x.q);
  q_head_ = q_filled_ = 0;
  recent_q_.assign(3, x.q);
  recent_theta_.assign(3, x.theta);
  recent_ = 1;
  link_noise_ = motor_noise_ = JointVector::Ones(n);
  last_h_ = Known(x);
  i1_ = d_ = theta_ = JointVector::Zero(n);
  std_ = JointVector::Constant(n, std::numeric_limits<double>::infinity());
  head_ = 0;
  filled_ = 0;
  armed_ = false;
  ring_[head_] = d_;
  head_ = 1 % ring_.size();
  filled_ = 1;
  g_ = 0.0;
  best_window_ = 0;
  last_time_ = x.time;
  initialized_ = true;
}

void MomentumGlr::TrackNoise(const MeasuredState& x) {
  if (recent_ >= 3) {
    const double s2 = config_.noise_std * config_.noise_std;
    const double a = std::min(dt_ / config_.noise_tracking_time, 1.0);
    for (int j = 0; j < model_.num_joints(); ++j) {
      const double dq = x.q[j] - 3.0 * recent_q_[0][j] + 3.0 * recent_q_[1][j] - recent_q_[2][j];
      link_noise_[j] += a * (dq * dq / (20.0 * s2) - link_noise_[j]);
      if (model_.flexible()) {
        const double dt = x.theta[j] - 3.0 * recent_theta_[0][j] + 3.0 * recent_theta_[1][j] - recent_theta_[2][j];
        motor_noise_[j] += a * (dt * dt / (20.0 * s2) - motor_noise_[j]);
      }
    }
  } else {
    ++recent_;
  }
  recent_q_[2] = recent_q_[1];
  recent_q_[1] = recent_q_[0];
  recent_q_[0] = x.q;
  recent_theta_[2] = recent_theta_[1];
  recent_theta_[1] = recent_theta_[0];
  recent_theta_[0] = x.theta;
}

double MomentumGlr::Update(const MeasuredState& x) {
  if (!initialized_) {
    Reset(x);
    return g_;
  }
  const double dt = x.time - last_time_;
  if (!(dt > 0.0)) throw std::invalid_argument("MomentumGlr::Update: time must increase");
  if (std::abs(dt - dt_) > 1e-9 * dt_) {  // a gap: the fixed weights assume uniform samples
    Reset(x);
    return g_;
  }
  if (config_.noise_tracking_time > 0.0) TrackNoise(x);
  const JointMatrix m = dynamics_.MassMatrix(x.q);
  const JointVector h = Known(x);
  const JointVector impulse = KnownImpulse(model_, x, last_h_, h, dt);  // ∫β over the interval
  const JointVector i1 = i1_ + impulse;
  // D_k = D_{k−1} + ∫ M̂ dq − ∫ I1 dt (both by the trapezoid rule).
  d_ += 0.5 * (last_m_ + m) * (x.q - last_q_) - 0.5 * dt * (i1_ + i1);
  i1_ = i1;
  last_q_ = x.q;
  last_m_ = m;
  last_h_ = h;
  last_time_ = x.time;
  ring_[head_] = d_;
  slope_ring_[head_] = NoiseGain();
  head_ = (head_ + 1) % ring_.size();
  if (filled_ < ring_.size()) ++filled_;

  g_ = 0.0;
  best_window_ = 0;
  armed_ = false;
  theta_.setZero();
  std_.setConstant(std::numeric_limits<double>::infinity());
  const double s2 = config_.noise_std * config_.noise_std;
  const int nj = model_.num_joints();
  JointVector th(nj);
  const JointVector lq = noise_scale(), lt = motor_noise_scale();
  JointVector slope = JointVector::Zero(nj);  // max of ∂h/∂v over the window so far
  std::size_t scanned = 0;
  JointMatrix cov(nj, nj);
  for (std::size_t i = 0; i < weights_.size(); ++i) {
    const std::vector<double>& w = weights_[i];
    if (filled_ < w.size()) break;
    th.setZero();
    // Oldest sample of this window first: the newest is at head_ − 1.
    std::size_t idx = (head_ + ring_.size() - w.size()) % ring_.size();
    for (double wm : w) {
      th += wm * ring_[idx];
      if (++idx == ring_.size()) idx = 0;
    }
    for (; scanned < w.size(); ++scanned) {  // windows are nested: extend the max backwards
      slope = slope.cwiseMax(slope_ring_[(head_ + ring_.size() - 1 - scanned) % ring_.size()]);
    }
    // Cov(θ̂)/σ² = ‖w‖² M Λ Mᵀ + M Λ diag(u) + diag(u) Λ M + diag(λ s): see
    // the header (Λ: the link encoders' noise scales, λ_θ the motors').
    const NoiseSums& ns = noise_sums_[i];
    cov = norm2_[i] * (m * lq.asDiagonal() * m.transpose());
    for (int j = 0; j < nj; ++j) {
      const double gj = slope[j], kj = stiffness_[j], dj = damping_[j];
      const double u = gj * ns.we + kj * ns.wc;
      cov.row(j) += lq[j] * u * m.row(j);
      cov.col(j) += lq[j] * u * m.col(j);
      const double fj = gj - dj;  // the friction's share of the slope
      cov(j, j) += lq[j] * (gj * gj * ns.ee + 2.0 * gj * kj * ns.ec + kj * kj * ns.cc) +
                   lt[j] * (kj * kj * ns.cc + 2.0 * kj * dj * ns.ec + dj * dj * ns.ee) +
                   config_.friction_velocity_error * lq[j] * fj * fj * stencil_norm2_ * ns.cc;
    }
    cov *= s2;
    const double g = th.dot(cov.ldlt().solve(th));
    if (!armed_ || g > g_) {  // the first window tested, or a larger g
      armed_ = true;
      g_ = g;
      best_window_ = config_.windows[i];
      theta_ = th;
      std_ = cov.diagonal().cwiseSqrt();
    }
  }
  return g_;
}

}  // namespace cdi::observer
