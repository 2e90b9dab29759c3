#include "cdi/observer/momentum_glr.h"

#include <Eigen/Dense>
#include <algorithm>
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

int GlrStencilSpan(int velocity_window, int velocity_order) {
  return velocity_window == 1 ? 1 : velocity_order * velocity_window;
}

GlrWindowSolver::GlrWindowSolver(const MomentumGlrConfig& config, double nominal_period)
    : baseline_(config.baseline),
      velocity_window_(config.velocity_window),
      velocity_order_(config.velocity_order),
      span_(GlrStencilSpan(config.velocity_window, config.velocity_order)),
      dt_(nominal_period),
      long_interval_(std::max(config.long_interval, 1.5 * nominal_period)),
      ramp_trend_(config.ramp_trend) {
  Eigen::Index n = config.baseline + (config.windows.empty() ? 0 : config.windows.back());
  if (!config.ramp_windows.empty()) n = std::max<Eigen::Index>(n, config.ramp_baseline + config.ramp_windows.back());
  if (!config.still_windows.empty()) {
    n = std::max<Eigen::Index>(n, config.still_baseline + config.still_windows.back());
  }
  q_.resize(n, 5 + 2 * kMaxLongIntervals);
  w_.resize(n);
  c_.resize(n);
  e_.resize(n + span_);
}

bool GlrWindowSolver::Solve(Eigen::Ref<const Eigen::VectorXd> tau, int n, int baseline, GlrShape shape, bool trend) {
  const double* t = tau.data() + span_;  // t[m], m = −span … n − 1
  // The long intervals inside the window, each by the sample j it ends at.
  int longs[kMaxLongIntervals];
  int num_long = 0;
  for (int j = 1; j < n; ++j) {
    if (t[j] - t[j - 1] > long_interval_) {
      if (num_long == kMaxLongIntervals) return false;
      longs[num_long++] = j;
    }
  }
  // The columns 1, τ/Δt₀, (τ/Δt₀)², per long interval [m ≥ j] and
  // (τ_m − τ_j)₊/Δt₀, then s, each orthogonalized against those before it
  // (twice: orthogonal to rounding). A nuisance column that adds nothing (the
  // slope at j when j + 1 is long as well, or at the newest sample) is left out.
  int cols = 0;
  auto orthogonalize = [&](int k) {  // column k against 0 … cols − 1; returns its residual's norm
    auto x = q_.col(k).head(n);
    for (int pass = 0; pass < 2; ++pass) {
      for (int i = 0; i < cols; ++i) x -= q_.col(i).head(n).dot(x) * q_.col(i).head(n);
    }
    return x.norm();
  };
  auto keep = [&]() {  // the column at `cols`, normalized, if independent of those before
    const double norm0 = q_.col(cols).head(n).norm();
    const double r = orthogonalize(cols);
    if (!(r > 1e-9 * norm0)) return;
    q_.col(cols).head(n) /= r;
    ++cols;
  };
  for (int m = 0; m < n; ++m) q_(m, cols) = 1.0;
  keep();
  for (int m = 0; m < n; ++m) q_(m, cols) = t[m] / dt_;  // in samples
  keep();
  for (int m = 0; m < n; ++m) q_(m, cols) = (t[m] / dt_) * (t[m] / dt_);
  keep();
  if (trend) {
    for (int m = 0; m < n; ++m) q_(m, cols) = (t[m] / dt_) * (t[m] / dt_) * (t[m] / dt_) / n;
    keep();
  }
  nuisance_ = 0;
  for (int g = 0; g < num_long; ++g) {
    const int j = longs[g], before = cols;
    for (int m = 0; m < n; ++m) q_(m, cols) = m >= j ? 1.0 : 0.0;
    keep();
    if (j + 1 < n && !(g + 1 < num_long && longs[g + 1] == j + 1)) {
      for (int m = 0; m < n; ++m) q_(m, cols) = m > j ? (t[m] - t[j]) / dt_ : 0.0;
      keep();
    }
    nuisance_ += cols - before;
  }
  const double tc = t[baseline - 1];  // the last baseline sample
  for (int m = 0; m < n; ++m) q_(m, cols) = GlrShapeColumn(shape, t[m], tc);
  const double s_norm = q_.col(cols).head(n).norm();
  const double r = orthogonalize(cols);
  if (!(r > 1e-8 * s_norm)) return false;
  // w = r/‖r‖²: Σ w x = 0 for every other column x, Σ w s = rᵀs/‖r‖² = 1.
  sums_ = GlrWindowSums();
  w_.head(n) = q_.col(cols).head(n) / (r * r);
  sums_.norm2 = 1.0 / (r * r);
  // c_l = ¼Δt_l² w_l + b_l Σ_{m>l} w_m (τ_m − τ_l) + ¼(Δt_l² − Δt_{l+1}²) Σ_{m>l} w_m,
  // b_l = ½(Δt_l + Δt_{l+1}), by the suffix sums s0 = Σ_{m>l} w_m, s1 = Σ_{m>l} w_m τ_m.
  double s0 = 0.0, s1 = 0.0;
  for (int l = n - 1; l >= 0; --l) {
    const double dl = t[l] - t[l - 1];  // t[−1] exists: span ≥ 1
    const double dn = l + 1 < n ? t[l + 1] - t[l] : 0.0;
    c_[l] = 0.25 * dl * dl * w_[l] + 0.5 * (dl + dn) * (s1 - t[l] * s0) + 0.25 * (dl * dl - dn * dn) * s0;
    s0 += w_[l];
    s1 += w_[l] * t[l];
  }
  // e_i = Σ_l c_l a_{l,l−i}: sample l's stencil on the readings l, l − k₁ (, l − k₂).
  e_.head(span_ + n).setZero();
  double cca = 0.0;  // Σ_l c_l² ‖a_l‖²
  const int m = velocity_window_;
  for (int l = 0; l < n; ++l) {
    double a[3] = {0.0, 0.0, 0.0};
    const int k[3] = {0, m, 2 * m};
    int terms = 2;
    if (m == 1 || velocity_order_ == 1) {
      const double h = t[l] - t[l - m];
      a[0] = 1.0 / h;
      a[1] = -1.0 / h;
    } else {
      const double h1 = t[l] - t[l - m], h2 = t[l - m] - t[l - 2 * m];
      terms = 3;
      a[0] = (2.0 * h1 + h2) / (h1 * (h1 + h2));
      a[1] = -(h1 + h2) / (h1 * h2);
      a[2] = h1 / (h2 * (h1 + h2));
    }
    double aa = 0.0;
    for (int i = 0; i < terms; ++i) {
      e_[l - k[i] + span_] += c_[l] * a[i];
      aa += a[i] * a[i];
    }
    cca += c_[l] * c_[l] * aa;
  }
  for (int i = -span_; i < n; ++i) {
    const double ei = e_[i + span_], ci = i >= 0 ? c_[i] : 0.0, wi = i >= 0 ? w_[i] : 0.0;
    sums_.we += wi * ei;
    sums_.wc += wi * ci;
    sums_.ee += ei * ei;
    sums_.ec += ei * ci;
    sums_.cc += ci * ci;
  }
  sums_.stencil_norm2 = cca / sums_.cc;
  return true;
}

MomentumGlr::MomentumGlr(const Arm& model, const MomentumGlrConfig& config, bool friction_compensation,
                         double nominal_period)
    : model_(model),
      dynamics_(model_),
      config_(config),
      friction_compensation_(friction_compensation),
      dt_(nominal_period) {
  if ((config_.windows.empty() && config_.ramp_windows.empty() && config_.still_windows.empty()) ||
      config_.baseline < 3 || !(config_.noise_std > 0.0) ||
      (!config_.ramp_windows.empty() && config_.ramp_baseline < 3) ||
      (!config_.still_windows.empty() && config_.still_baseline < 3)) {
    throw std::invalid_argument("MomentumGlr: expected windows, baselines >= 3 and noise_std > 0");
  }
  if (!(config_.max_gap >= 0.0)) throw std::invalid_argument("MomentumGlr: max_gap must be >= 0");
  if (!(config_.still_range > 0.0)) throw std::invalid_argument("MomentumGlr: still_range must be > 0");
  for (const std::vector<int>* bank : {&config_.windows, &config_.ramp_windows, &config_.still_windows}) {
    for (std::size_t i = 0; i < bank->size(); ++i) {
      if ((*bank)[i] < 1 || (i > 0 && (*bank)[i] <= (*bank)[i - 1])) {
        throw std::invalid_argument("MomentumGlr: windows must be increasing and >= 1 sample");
      }
    }
  }
  for (int w : config_.windows) windows_.push_back({config_.baseline, w, GlrShape::kStep, false, false});
  for (int w : config_.ramp_windows) {
    windows_.push_back({config_.ramp_baseline, w, GlrShape::kRamp, config_.ramp_trend, false});
  }
  for (int w : config_.still_windows) windows_.push_back({config_.still_baseline, w, GlrShape::kRamp, false, true});
  for (std::size_t i = 0; i < windows_.size(); ++i) order_.push_back(i);
  std::stable_sort(order_.begin(), order_.end(), [&](std::size_t a, std::size_t b) {
    return windows_[a].baseline + windows_[a].length < windows_[b].baseline + windows_[b].length;
  });
  // Weights of θ̂ for each window: row 4 of (XᵀX)⁻¹Xᵀ, X = [1, τ, τ², s].
  std::size_t longest = 0;
  for (const Window& win : windows_) {
    const int n = win.baseline + win.length;
    longest = std::max(longest, static_cast<std::size_t>(n));
    const bool trend = win.trend;
    const int k = trend ? 5 : 4;
    Eigen::MatrixXd x(n, k);
    for (int m = 0; m < n; ++m) {
      const double tau = (m - (n - 1)) * dt_;                // 0 at the newest sample
      const double tc = (win.baseline - 1 - (n - 1)) * dt_;  // the last baseline sample
      x(m, 0) = 1.0;
      x(m, 1) = tau / dt_;  // in samples: keeps XᵀX well conditioned
      x(m, 2) = (tau / dt_) * (tau / dt_);
      if (trend) x(m, 3) = (tau / dt_) * (tau / dt_) * (tau / dt_) / n;
      x(m, k - 1) = GlrShapeColumn(win.shape, tau, tc);
    }
    const Eigen::MatrixXd xtx = x.transpose() * x;
    const Eigen::VectorXd last = Eigen::VectorXd::Unit(k, k - 1);  // θ is the last column's coefficient
    const Eigen::VectorXd w_vec = x * xtx.ldlt().solve(last);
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
  ring_.resize(longest);
  slope_ring_.resize(ring_.size());
  motor_slope_ring_.resize(ring_.size());
  span_ = GlrStencilSpan(mw, config_.velocity_order);
  dt_ring_.resize(ring_.size() + static_cast<std::size_t>(span_));
  uniform_cap_ = dt_ring_.size();
  tau_.resize(static_cast<Eigen::Index>(dt_ring_.size()));
  solver_ = GlrWindowSolver(config_, dt_);
  q_hist_.resize(static_cast<std::size_t>(config_.velocity_order * config_.velocity_window + 1));
  theta_hist_.resize(q_hist_.size());
  const int nj = model_.num_joints();
  stiffness_ = damping_ = rotor_inertia_ = JointVector::Zero(nj);
  total_ = model_.flexible() && config_.balance == GlrBalance::kTotal;
  for (int j = 0; j < nj && model_.flexible(); ++j) {
    rotor_inertia_[j] = model_.flexibility(j).rotor_inertia;
    if (total_) continue;  // the transmission torque cancels in the total balance
    stiffness_[j] = model_.flexibility(j).stiffness;
    damping_[j] = model_.flexibility(j).damping;
  }
  theta_ = d_ = i1_ = JointVector::Zero(nj);
  still_anchor_ = JointVector::Zero(nj);
  std_ = JointVector::Constant(nj, std::numeric_limits<double>::infinity());
}

JointVector MomentumGlr::Known(const MeasuredState& x) {
  q_hist_[q_head_] = x.q;
  theta_hist_[q_head_] = x.theta;
  q_head_ = (q_head_ + 1) % q_hist_.size();
  if (q_filled_ < q_hist_.size()) ++q_filled_;
  if (config_.velocity_window == 1 || q_filled_ < q_hist_.size()) return KnownAt(x);
  const std::size_t size = q_hist_.size(), m = static_cast<std::size_t>(config_.velocity_window);
  const std::size_t oldest = q_head_;  // written velocity_order·m samples ago
  MeasuredState s = x;
  if (uniform_run_ >= size - 1) {  // every interval of the stencil is the nominal period
    const double span = static_cast<double>(m) * dt_;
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
  } else {
    // The actual spans: h1 = t_k − t_{k−m}, h2 = t_{k−m} − t_{k−2m} (the
    // intervals in dt_ring_, the newest at dt_head_ − 1).
    double h1 = 0.0, h2 = 0.0;
    for (std::size_t i = 0; i < size - 1; ++i) {
      (i < m ? h1 : h2) += dt_ring_[(dt_head_ + dt_ring_.size() - 1 - i) % dt_ring_.size()];
    }
    if (config_.velocity_order == 1) {
      s.qd = (x.q - q_hist_[oldest]) / h1;
      s.thetad = model_.flexible() ? JointVector((x.theta - theta_hist_[oldest]) / h1) : s.qd;
    } else {
      // The derivative at t_k of the quadratic through the three readings.
      const std::size_t mid = (oldest + m) % size;
      const double a0 = (2.0 * h1 + h2) / (h1 * (h1 + h2)), a1 = -(h1 + h2) / (h1 * h2), a2 = h1 / (h2 * (h1 + h2));
      s.qd = a0 * x.q + a1 * q_hist_[mid] + a2 * q_hist_[oldest];
      s.thetad =
          model_.flexible() ? JointVector(a0 * x.theta + a1 * theta_hist_[mid] + a2 * theta_hist_[oldest]) : s.qd;
    }
  }
  return KnownAt(s);
}

JointVector MomentumGlr::KnownAt(const MeasuredState& s) {
  velocity_used_ = s.qd;
  motor_velocity_used_ = s.thetad;
  if (!total_) return cdi::observer::KnownForce(dynamics_, s, friction_compensation_);
  // ṗ = τ_m + Ĉᵀq̇ − ĝ − τ̂_f(q̇) − τ̂_fm(θ̇) + τ_e for p = M̂ q̇ + B θ̇ (τ_m held:
  // Update adds its impulse).
  JointVector h = dynamics_.CoriolisTransposeTimesVelocity(s.q, s.qd) - dynamics_.GravityTorque(s.q);
  if (friction_compensation_) h -= dynamics_.JointFrictionTorque(s.qd) + dynamics_.MotorFrictionTorque(s.thetad);
  return h;
}

JointVector MomentumGlr::MotorNoiseGain() const {
  const int n = model_.num_joints();
  JointVector g = JointVector::Zero(n);
  if (!total_ || !friction_compensation_) return g;
  const double vs = model_.chain.coulomb_smoothing_velocity;
  for (int j = 0; j < n; ++j) {
    const model::JointFlexibility& f = model_.flexibility(j);
    const double t = std::tanh(motor_velocity_used_[j] / vs);
    g[j] = f.motor_viscous_friction + f.motor_coulomb_friction / vs * (1.0 - t * t);
  }
  return g;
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
  last_theta_ = x.theta;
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
  // The time before x is unknown: nominal intervals (they only shape the
  // stencil of the first samples, which use the sensor's velocity).
  std::fill(dt_ring_.begin(), dt_ring_.end(), dt_);
  dt_head_ = 0;
  uniform_run_ = uniform_cap_;
  ring_[head_] = d_;
  head_ = 1 % ring_.size();
  filled_ = 1;
  g_ = 0.0;
  best_window_ = 0;
  best_shape_ = GlrShape::kStep;
  best_still_ = false;
  still_anchor_ = x.q;
  still_run_ = 1;
  last_time_ = x.time;
  initialized_ = true;
}

void MomentumGlr::TrackNoise(const MeasuredState& x) {
  if (recent_ >= 3 && uniform_run_ >= 3) {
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
  } else if (recent_ >= 3) {
    // The third divided difference over the actual times u_i (u_0 = 0 the
    // newest), × 6Δt₀³: a_i = 6Δt₀³ / Π_{j≠i} (u_i − u_j), which is
    // (1, −3, 3, −1) on the nominal grid; its variance is σ² Σ a_i².
    const std::size_t size = dt_ring_.size();
    double u[4] = {0.0, 0.0, 0.0, 0.0};
    for (int i = 1; i < 4; ++i) {
      u[i] = u[i - 1] - dt_ring_[(dt_head_ + size - static_cast<std::size_t>(i)) % size];
    }
    double c[4], norm2 = 0.0;
    for (int i = 0; i < 4; ++i) {
      double p = 1.0;
      for (int j = 0; j < 4; ++j) {
        if (j != i) p *= (u[i] - u[j]) / dt_;
      }
      c[i] = 6.0 / p;
      norm2 += c[i] * c[i];
    }
    const double s2 = config_.noise_std * config_.noise_std * norm2;
    const double a = std::min(dt_ring_[(dt_head_ + size - 1) % size] / config_.noise_tracking_time, 1.0);
    for (int j = 0; j < model_.num_joints(); ++j) {
      const double dq = c[0] * x.q[j] + c[1] * recent_q_[0][j] + c[2] * recent_q_[1][j] + c[3] * recent_q_[2][j];
      link_noise_[j] += a * (dq * dq / s2 - link_noise_[j]);
      if (model_.flexible()) {
        const double dt =
            c[0] * x.theta[j] + c[1] * recent_theta_[0][j] + c[2] * recent_theta_[1][j] + c[3] * recent_theta_[2][j];
        motor_noise_[j] += a * (dt * dt / s2 - motor_noise_[j]);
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
  const bool nominal = !(std::abs(dt - dt_) > 1e-9 * dt_);
  if (!nominal && dt > std::max(config_.max_gap, dt_)) {  // a gap too long to bridge
    Reset(x);
    return g_;
  }
  uniform_run_ = nominal ? std::min(uniform_run_ + 1, uniform_cap_) : 0;
  dt_ring_[dt_head_] = dt;
  dt_head_ = (dt_head_ + 1) % dt_ring_.size();
  if (config_.noise_tracking_time > 0.0) TrackNoise(x);
  const JointMatrix m = dynamics_.MassMatrix(x.q);
  const JointVector h = Known(x);
  JointVector impulse = KnownImpulse(model_, x, last_h_, h, dt);  // ∫β over the interval
  if (total_) impulse += dt * x.tau_motor;                        // the held motor torque acts on the rotors
  const JointVector i1 = i1_ + impulse;
  // D_k = D_{k−1} + ∫ M̂ dq (+ B Δθ, total) − ∫ I1 dt (by the trapezoid rule).
  d_ += 0.5 * (last_m_ + m) * (x.q - last_q_) - 0.5 * dt * (i1_ + i1);
  if (total_) d_ += rotor_inertia_.cwiseProduct(x.theta - last_theta_);
  i1_ = i1;
  last_q_ = x.q;
  last_theta_ = x.theta;
  last_m_ = m;
  last_h_ = h;
  last_time_ = x.time;
  ring_[head_] = d_;
  slope_ring_[head_] = NoiseGain();
  if (total_) motor_slope_ring_[head_] = MotorNoiseGain();  // read by the total balance only
  head_ = (head_ + 1) % ring_.size();
  if (filled_ < ring_.size()) ++filled_;
  if (((x.q - still_anchor_).cwiseAbs().array() > 0.5 * config_.still_range).any()) {
    still_anchor_ = x.q;  // a still period begins here
    still_run_ = 1;
  } else if (still_run_ < ring_.size()) {
    ++still_run_;
  }

  g_ = 0.0;
  best_window_ = 0;
  best_shape_ = GlrShape::kStep;
  best_still_ = false;
  armed_ = false;
  theta_.setZero();
  std_.setConstant(std::numeric_limits<double>::infinity());
  const double s2 = config_.noise_std * config_.noise_std;
  const int nj = model_.num_joints();
  JointVector th(nj);
  const JointVector lq = noise_scale(), lt = motor_noise_scale();
  JointVector slope = JointVector::Zero(nj);        // max of ∂h/∂v over the window so far
  JointVector motor_slope = JointVector::Zero(nj);  // and of ∂h/∂θ̇ (the total balance)
  std::size_t scanned = 0;
  JointMatrix cov(nj, nj);
  bool times_known = false;  // tau_ holds the ring's times (the general path)
  for (std::size_t i : order_) {
    const std::size_t n = weights_[i].size();
    if (filled_ < n) break;
    if (windows_[i].still && still_run_ < n) continue;  // the arm moved inside this window
    // The precomputed weights where every interval over the window and its
    // stencil's span is nominal; else the window's own (GlrWindowSolver).
    const double* w = weights_[i].data();
    double norm2 = norm2_[i], a2 = stencil_norm2_;
    NoiseSums ns = noise_sums_[i];
    if (config_.force_general_path || uniform_run_ + 1 < n + static_cast<std::size_t>(span_)) {
      const std::size_t size = dt_ring_.size();
      if (!times_known) {  // τ of the ring's samples, newest (0) last
        tau_[static_cast<Eigen::Index>(size) - 1] = 0.0;
        for (std::size_t k = size - 1; k > 0; --k) {
          tau_[static_cast<Eigen::Index>(k) - 1] = tau_[static_cast<Eigen::Index>(k)] - dt_ring_[(dt_head_ + k) % size];
        }
        times_known = true;
      }
      const auto len = static_cast<Eigen::Index>(n) + span_;
      if (!solver_.Solve(tau_.tail(len), static_cast<int>(n), windows_[i].baseline, windows_[i].shape,
                         windows_[i].trend)) {
        continue;  // not testable: see Solve
      }
      const GlrWindowSums& gs = solver_.sums();
      w = solver_.weights().data();
      norm2 = gs.norm2;
      a2 = gs.stencil_norm2;
      ns = {gs.we, gs.wc, gs.ee, gs.ec, gs.cc};
    }
    th.setZero();
    // Oldest sample of this window first: the newest is at head_ − 1.
    std::size_t idx = (head_ + ring_.size() - n) % ring_.size();
    for (std::size_t k = 0; k < n; ++k) {
      th += w[k] * ring_[idx];
      if (++idx == ring_.size()) idx = 0;
    }
    for (; scanned < n; ++scanned) {  // windows are nested: extend the max backwards
      const std::size_t at = (head_ + ring_.size() - 1 - scanned) % ring_.size();
      slope = slope.cwiseMax(slope_ring_[at]);
      if (total_) motor_slope = motor_slope.cwiseMax(motor_slope_ring_[at]);
    }
    // Cov(θ̂)/σ² = ‖w‖² M Λ Mᵀ + M Λ diag(u) + diag(u) Λ M + diag(λ s): see
    // the header (Λ: the link encoders' noise scales, λ_θ the motors'). The
    // total balance has no transmission terms (K = D = 0 here) and adds the
    // motor encoders' paths, B n_θ and the motor friction's slope G_m through
    // the stencil: λ_θ (B² ‖w‖² + 2 B G_m Σwe + G_m² Σe²) on the diagonal.
    cov = norm2 * (m * lq.asDiagonal() * m.transpose());
    for (int j = 0; j < nj; ++j) {
      const double gj = slope[j], kj = stiffness_[j], dj = damping_[j];
      const double u = gj * ns.we + kj * ns.wc;
      cov.row(j) += lq[j] * u * m.row(j);
      cov.col(j) += lq[j] * u * m.col(j);
      const double fj = gj - dj;  // the friction's share of the slope
      cov(j, j) += lq[j] * (gj * gj * ns.ee + 2.0 * gj * kj * ns.ec + kj * kj * ns.cc) +
                   lt[j] * (kj * kj * ns.cc + 2.0 * kj * dj * ns.ec + dj * dj * ns.ee) +
                   config_.friction_velocity_error * lq[j] * fj * fj * a2 * ns.cc;
      if (total_) {
        const double bj = rotor_inertia_[j], mj = motor_slope[j];
        cov(j, j) += lt[j] * (bj * bj * norm2 + 2.0 * bj * mj * ns.we + mj * mj * ns.ee) +
                     config_.friction_velocity_error * lt[j] * mj * mj * a2 * ns.cc;
      }
    }
    cov *= s2;
    const double g = th.dot(cov.ldlt().solve(th));
    if (!armed_ || g > g_) {  // the first window tested, or a larger g
      armed_ = true;
      g_ = g;
      best_window_ = windows_[i].length;
      best_shape_ = windows_[i].shape;
      best_still_ = windows_[i].still;
      theta_ = th;
      std_ = cov.diagonal().cwiseSqrt();
    }
  }
  return g_;
}

}  // namespace cdi::observer
