#include "cdi/observer/momentum_glr.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "cdi/model/arm_dynamics.h"
#include "cdi/observer/momentum_observer.h"

namespace cdi {

MomentumGlr::MomentumGlr(const ArmModel& model, const MomentumGlrConfig& config, bool friction_compensation,
                         double nominal_period)
    : model_(model), config_(config), friction_compensation_(friction_compensation), dt_(nominal_period) {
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
      const double tau = (m - (n - 1)) * dt_;             // 0 at the newest sample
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
  ring_.resize(static_cast<std::size_t>(config_.baseline + config_.windows.back()));
  if (config_.velocity_window < 1) throw std::invalid_argument("MomentumGlr: velocity_window must be >= 1");
  if (config_.velocity_order != 1 && config_.velocity_order != 2) {
    throw std::invalid_argument("MomentumGlr: velocity_order must be 1 or 2");
  }
  q_hist_.resize(static_cast<std::size_t>(config_.velocity_order * config_.velocity_window + 1));
  theta_hist_.resize(q_hist_.size());
  const int nj = model_.num_joints();
  theta_ = d_ = i1_ = JointVector::Zero(nj);
  std_ = JointVector::Constant(nj, std::numeric_limits<double>::infinity());
}

JointVector MomentumGlr::Known(const MeasuredState& x) {
  q_hist_[q_head_] = x.q;
  theta_hist_[q_head_] = x.theta;
  q_head_ = (q_head_ + 1) % q_hist_.size();
  if (q_filled_ < q_hist_.size()) ++q_filled_;
  if (config_.velocity_window == 1 || q_filled_ < q_hist_.size()) return cdi::KnownForce(model_, x, friction_compensation_);
  const std::size_t size = q_hist_.size(), m = static_cast<std::size_t>(config_.velocity_window);
  const std::size_t oldest = q_head_;  // written velocity_order·m samples ago
  const double span = static_cast<double>(m) * dt_;
  MeasuredState s = x;
  if (config_.velocity_order == 1) {
    s.qd = (x.q - q_hist_[oldest]) / span;
    s.thetad = model_.flexible ? JointVector((x.theta - theta_hist_[oldest]) / span) : s.qd;
  } else {
    const std::size_t mid = (oldest + m) % size;  // m samples ago
    s.qd = (3.0 * x.q - 4.0 * q_hist_[mid] + q_hist_[oldest]) / (2.0 * span);
    s.thetad = model_.flexible
                   ? JointVector((3.0 * x.theta - 4.0 * theta_hist_[mid] + theta_hist_[oldest]) / (2.0 * span))
                   : s.qd;
  }
  return cdi::KnownForce(model_, s, friction_compensation_);
}

void MomentumGlr::Reset(const MeasuredState& x) {
  const int n = model_.num_joints();
  last_q_ = x.q;
  last_m_ = MassMatrix(model_, x.q);
  q_head_ = q_filled_ = 0;
  last_h_ = Known(x);
  i1_ = d_ = theta_ = JointVector::Zero(n);
  std_ = JointVector::Constant(n, std::numeric_limits<double>::infinity());
  head_ = 0;
  filled_ = 0;
  ring_[head_] = d_;
  head_ = 1 % ring_.size();
  filled_ = 1;
  g_ = 0.0;
  best_window_ = 0;
  last_time_ = x.time;
  initialized_ = true;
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
  const JointMatrix m = MassMatrix(model_, x.q);
  const JointVector h = Known(x);
  JointVector impulse = 0.5 * dt * (last_h_ + h);  // ∫β over the interval
  if (!model_.flexible) impulse += dt * x.tau_motor;
  const JointVector i1 = i1_ + impulse;
  // D_k = D_{k−1} + ∫ M̂ dq − ∫ I1 dt (both by the trapezoid rule).
  d_ += 0.5 * (last_m_ + m) * (x.q - last_q_) - 0.5 * dt * (i1_ + i1);
  i1_ = i1;
  last_q_ = x.q;
  last_m_ = m;
  last_h_ = h;
  last_time_ = x.time;
  ring_[head_] = d_;
  head_ = (head_ + 1) % ring_.size();
  if (filled_ < ring_.size()) ++filled_;

  g_ = 0.0;
  best_window_ = 0;
  theta_.setZero();
  std_.setConstant(std::numeric_limits<double>::infinity());
  const JointMatrix mmt = m * m.transpose();
  const auto ldlt = mmt.ldlt();
  const JointVector mmt_diag = mmt.diagonal();
  const double s2 = config_.noise_std * config_.noise_std;
  JointVector th(model_.num_joints());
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
    const double g = th.dot(ldlt.solve(th)) / (s2 * norm2_[i]);
    if (i == 0 || g > g_) {
      g_ = g;
      best_window_ = config_.windows[i];
      theta_ = th;
      std_ = (mmt_diag * (s2 * norm2_[i])).cwiseSqrt();
    }
  }
  return g_;
}

}  // namespace cdi
