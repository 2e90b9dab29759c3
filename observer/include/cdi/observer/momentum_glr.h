#pragma once
/// @file
/// A change detector that does not differentiate the encoders: a windowed
/// generalized likelihood ratio (GLR) test on the twice-integrated momentum
/// balance, all joints together (DESIGN.md §9; Basseville & Nikiforov 1993
/// for GLR). Eigen + cdi::model only.
///
/// With p = M̂(q) q̇ and the known force β of momentum_observer.h (eq. 4; the
/// link side of eq. 8 for a flexible arm),
///   D(t) = ∫₀ᵗ p ds − ∫₀ᵗ ∫₀ˢ β du ds = ∫₀ᵗ ∫₀ˢ τ_e du ds + model error + noise.
/// The first integral is ∫ M̂(q) dq: it needs positions only, by the
/// trapezoid rule in q, P_k = P_{k−1} + ½ (M̂(q_k) + M̂(q_{k−1})) (q_k − q_{k−1}),
/// so encoder noise n (σ per joint) enters D as M̂ n_k, white and small,
/// where it enters p = M̂ q̇ through the differenced velocity at full
/// strength. β is integrated like the observers integrate it (held torque
/// exactly, the rest by the trapezoid rule), then once more by the trapezoid.
/// A step of τ_e at t_c adds τ_e (t − t_c)²/2 to D, whatever the controller
/// does (its torque is part of β).
///
/// Test at sample k, for each window W of a bank: over the last L + W samples
/// (L: `baseline`) fit per joint
///   D_m = c0 + c1 τ_m + c2 τ_m² + θ s_m,   s_m = ½ (τ_m − τ_c)² for τ_m > τ_c, else 0,
/// with τ_c the last sample before the window: the quadratic absorbs the
/// slowly varying model error, θ is a step of τ_e at the window's start. For
/// uniform sampling the least-squares θ̂ = Σ_m w_m D_m with fixed weights w,
/// an unbiased estimate of τ_e with covariance σ² ‖w‖² M̂ M̂ᵀ. The statistic
///   g_W = ‖M̂⁻¹ θ̂‖² / (σ² ‖w‖²)
/// is χ² with n degrees of freedom under noise alone, and its mean is
/// n + ‖M̂⁻¹ τ_e‖² Σ s² / σ² (× the fit's efficiency) after a step at τ_c:
/// the matched filter of the statistical limit, less what the baseline fit
/// costs. The detector reports g = max_W g_W, the estimate θ̂ of that window
/// and its per-joint standard deviation σ ‖w‖ √(M̂M̂ᵀ)_jj (so z_j = θ̂_j / std_j).
/// σ is the assumed encoder noise (`noise_std`; only a scale: thresholds on g
/// are calibrated). A gap in the samples (Δt ≠ nominal) restarts the window.
/// Velocity in β: the differenced encoder velocity is noise near rest
/// (σ_v ≈ 0.012 rad/s against the 0.01 rad/s of the Coulomb model's tanh),
/// so Coulomb friction would switch at random while the arm stands still;
/// `velocity_window` m averages the velocity over m samples (noise / m, lag
/// m/2 samples) for those terms.

#include <vector>

#include "cdi/model/arm_model.h"
#include "cdi/model/measured_state.h"
#include "cdi/model/types.h"

namespace cdi {

struct MomentumGlrConfig {
  std::vector<int> windows{4, 8, 16, 32};  ///< W [samples], increasing
  int baseline = 48;                       ///< L [samples]
  double noise_std = 8.5e-6;               ///< σ of one encoder reading [rad]
  /// m [samples]: β's velocity terms (friction, Cᵀq̇, transmission damping)
  /// use (q_k − q_{k−m})/(mΔt) instead of the sample's velocity; 1 = as measured.
  int velocity_window = 1;
  /// 1: that average (lags by m/2 samples); 2: the second-order backward
  /// difference (3q_k − 4q_{k−m} + q_{k−2m})/(2mΔt), exact for a quadratic
  /// q(t): no lag at a velocity reversal, noise ×1.6.
  int velocity_order = 1;
};

class MomentumGlr {
 public:
  MomentumGlr(const ArmModel& model, const MomentumGlrConfig& config, bool friction_compensation,
              double nominal_period);

  /// Starts at sample x (D = 0, empty window).
  void Reset(const MeasuredState& x);
  /// Advances to sample x; returns g (0 until L + W_min samples are in).
  double Update(const MeasuredState& x);

  double statistic() const { return g_; }
  /// θ̂ of the window that gave g: the estimate of τ_e [N·m].
  const JointVector& estimate() const { return theta_; }
  /// Standard deviation of that window's θ̂_j under noise alone,
  /// σ ‖w‖ √(M̂M̂ᵀ)_jj [N·m] (of the shortest window while none is full: +∞).
  const JointVector& estimate_std() const { return std_; }
  /// W [samples] of that window (0 when g = 0).
  int window() const { return best_window_; }
  /// D at the last sample [N·m·s²] (for tests).
  const JointVector& integrated_balance() const { return d_; }
  /// Σ_m w_m² and Σ_m w_m s_m (= 1) of window i, for tests.
  double weight_norm2(std::size_t i) const { return norm2_[i]; }
  const std::vector<double>& weights(std::size_t i) const { return weights_[i]; }
  const MomentumGlrConfig& config() const { return config_; }
  const ArmModel& model() const { return model_; }

 private:
  // β's known force at x, with the averaged velocity (velocity_window).
  JointVector Known(const MeasuredState& x);

  ArmModel model_;
  MomentumGlrConfig config_;
  bool friction_compensation_;
  double dt_;
  std::vector<std::vector<double>> weights_;  // per window, oldest sample first
  std::vector<double> norm2_;
  // Ring buffer of D over the longest window.
  std::vector<JointVector> ring_;
  std::vector<JointVector> q_hist_, theta_hist_;  // last m + 1 angles, for the averaged velocity
  std::size_t q_head_ = 0, q_filled_ = 0;
  std::size_t head_ = 0, filled_ = 0;
  bool initialized_ = false;
  double last_time_ = 0.0;
  JointVector last_q_, last_h_, i1_, d_, theta_, std_;
  JointMatrix last_m_;
  double g_ = 0.0;
  int best_window_ = 0;
};

}  // namespace cdi
