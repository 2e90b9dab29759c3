#pragma once
/// @file
/// A change detector that does not differentiate the encoders: a windowed
/// generalized likelihood ratio (GLR) test on the twice-integrated momentum
/// balance, all joints together (docs/theory/glr.md; Basseville & Nikiforov 1993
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
/// an unbiased estimate of τ_e. Its covariance under encoder noise alone
/// (σ per reading, white; Monte Carlo test in momentum_glr_test.cc) has two
/// paths: the angles themselves, through ∫M̂ dq (M̂ n_m), and the angles
/// through β's velocity-dependent terms and, for a flexible arm, its
/// elastic torque, twice integrated: θ̂ ∋ −Σ_l c_l h_l with c_l the weight of
/// a unit impulse at sample l (c_l = Δt²(Σ_{m>l} w_m (m − l) + w_l/4)), the
/// velocity a stencil a of the angles (e = c ⋆ a), ∂h/∂v = G (friction
/// slope f_v + f_c/v_s sech²(v/v_s) with compensation on, plus the damping D,
/// its largest value over the window), stiffness K:
///   Cov(θ̂)/σ² = ‖w‖² M̂M̂ᵀ + M̂ diag(u) + diag(u) M̂ + diag(s),
///   u_j = G_j Σw e + K_j Σw c,
///   s_j = (G_j² + D_j²) Σe² + 2 G_j K_j Σe c + 2 K_j² Σc² + 2 K_j D_j Σe c.
/// At rest the friction slope is f_c/v_s (10 N·m·s/rad here) and the
/// velocity noise makes τ̂_f noise of ≈ 0.03 N·m; the elastic torque of the
/// flexible arm carries K·√2σ ≈ 0.04 N·m: neither is small beside M̂n. The
/// statistic
///   g_W = θ̂ᵀ Cov(θ̂)⁻¹ θ̂
/// is χ² with n degrees of freedom under noise alone, and its mean is
/// n + τ_eᵀ Cov⁻¹ τ_e (× the fit's efficiency) after a step at τ_c:
/// the matched filter of the statistical limit, less what the baseline fit
/// costs. The detector reports g = max_W g_W, the estimate θ̂ of that window
/// and its per-joint standard deviation σ ‖w‖ √(M̂M̂ᵀ)_jj (so z_j = θ̂_j / std_j).
/// σ is the assumed encoder noise (`noise_std`), scaled up where the
/// readings show more (`noise_tracking_time`); thresholds on g are
/// calibrated. A gap in the samples (Δt ≠ nominal) restarts the window.
/// Velocity in β: the differenced encoder velocity is noise near rest
/// (σ_v ≈ 0.012 rad/s against the 0.01 rad/s of the Coulomb model's tanh),
/// so Coulomb friction would switch at random while the arm stands still;
/// `velocity_window` m averages the velocity over m samples (noise / m, lag
/// m/2 samples) for those terms.

#include <vector>

#include "cdi/model/arm.h"
#include "cdi/model/chain_dynamics.h"
#include "cdi/model/measured_state.h"
#include "cdi/model/types.h"

namespace cdi::observer {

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
  /// τ [s] of a running estimate of the encoders' effective noise: the
  /// third difference of each reading, q_k − 3q_{k−1} + 3q_{k−2} − q_{k−3},
  /// has variance 20σ² for white noise and is blind to motion (q⃛Δt³ ≈ 1e-7
  /// rad) and to a collision (a step of q̈: Δt² × 1 rad/s²). When it shows
  /// more noise than noise_std (a quantized encoder at rest, where the noise
  /// dithers the reading across one level: up to δ/2 instead of δ/√12), the
  /// covariance is scaled up by that ratio; never down. 0 = off.
  double noise_tracking_time = 0.2;
  /// The friction's error through the velocity estimate, counted once more
  /// as if independent from sample to sample (× this; 0 = only the white-
  /// noise path): a quantized encoder near rest makes that error structured
  /// (the arm creeps between two levels, the estimate sees steps of one
  /// level), and the stencil's white-noise path lets it cancel where it does
  /// not. Per sample: the friction slope × σ ‖a‖ (‖a‖: the velocity
  /// stencil's norm), through the twice-integrated path c. Where the arm
  /// moves the slope is f_v alone and this is negligible.
  double friction_velocity_error = 1.0;
};

class MomentumGlr {
 public:
  /// @param model the detector's model of the arm (it may differ from the plant)
  /// @param config windows, baseline, noise and velocity estimate of the test
  /// @param friction_compensation true to subtract the model's friction from the known force
  /// @param nominal_period the sample period the windows are counted in [s], > 0
  /// @throws std::invalid_argument if the windows are not increasing and ≥ 1 sample, the baseline <
  ///   3, noise_std ≤ 0, or the velocity window or order is out of range
  MomentumGlr(const model::Arm& model, const MomentumGlrConfig& config, bool friction_compensation,
              double nominal_period);

  /// Starts at sample x (D = 0, empty window).
  /// @param x the first measured sample
  void Reset(const model::MeasuredState& x);
  /// Advances to sample x; returns g (0 until L + W_min samples are in).
  /// @param x the measured sample (time [s], q, q̇, motor torque; θ, θ̇ for a flexible arm), its
  ///   time after the previous sample's
  /// @returns the statistic g [−], ≥ 0
  /// @throws std::invalid_argument if x.time does not increase
  double Update(const model::MeasuredState& x);

  /// True when the last update computed g from at least one full window
  /// (L + W_min samples since the last Reset, the reset sample included):
  /// only then can g exceed a threshold. False after Reset (and so after a
  /// gap) until the shortest window is full again.
  bool armed() const { return armed_; }

  /// The statistic g of the last update [−].
  double statistic() const { return g_; }
  /// θ̂ of the window that gave g: the estimate of τ_e [N·m].
  const model::JointVector& estimate() const { return theta_; }
  /// Standard deviation of that window's θ̂_j under noise alone,
  /// √Cov(θ̂)_jj [N·m] (of the shortest window while none is full: +∞).
  const model::JointVector& estimate_std() const { return std_; }
  /// W [samples] of that window (0 when g = 0).
  int window() const { return best_window_; }
  /// Current scale of each link encoder's noise variance (≥ 1; see
  /// noise_tracking_time), and of each motor encoder's (flexible arms).
  model::JointVector noise_scale() const { return link_noise_.cwiseMax(1.0); }
  /// The same for each motor encoder (flexible arms; ≥ 1).
  model::JointVector motor_noise_scale() const { return motor_noise_.cwiseMax(1.0); }
  /// D at the last sample [N·m·s²] (for tests).
  const model::JointVector& integrated_balance() const { return d_; }
  /// Σ_m w_m² and Σ_m w_m s_m (= 1) of window i, for tests.
  /// @param i window index, 0-based, in [0, number of windows)
  /// @returns Σ_m w_m² [−]
  double weight_norm2(std::size_t i) const { return norm2_[i]; }
  /// @param i window index, 0-based, in [0, number of windows)
  /// @returns the weights w_m of that window, one per sample
  const std::vector<double>& weights(std::size_t i) const { return weights_[i]; }
  /// The test's configuration.
  const MomentumGlrConfig& config() const { return config_; }
  /// The detector's model of the arm.
  const model::Arm& model() const { return model_; }

 private:
  // β's known force at x, with the averaged velocity (velocity_window).
  model::JointVector Known(const model::MeasuredState& x);
  // ∂h/∂v per joint at the velocity Known() last used (friction slope and
  // transmission damping).
  model::JointVector NoiseGain() const;
  // Updates the running noise estimate with reading x.
  void TrackNoise(const model::MeasuredState& x);

  // Per window, the sums the covariance needs (see the file comment).
  struct NoiseSums {
    double we = 0.0, wc = 0.0, ee = 0.0, ec = 0.0, cc = 0.0;
  };
  std::vector<NoiseSums> noise_sums_;
  std::vector<model::JointVector> slope_ring_;  // NoiseGain() per sample, beside ring_
  double stencil_norm2_ = 0.0;                  // Σ a_s² of the velocity stencil [1/s²]
  model::JointVector stiffness_, damping_;      // K, D per joint (flexible; zero for a rigid arm)
  model::JointVector velocity_used_;
  // Third differences of the readings (link and, flexible, motor angles).
  std::vector<model::JointVector> recent_q_, recent_theta_;  // the last 3 readings, newest first
  std::size_t recent_ = 0;
  // Running means of d3² / (20σ²) per joint, link and motor encoders.
  model::JointVector link_noise_, motor_noise_;

  model::Arm model_;
  // The model's dynamics with their workspace (chain_dynamics.h): evaluating
  // them changes only the workspace, hence mutable.
  mutable model::ChainDynamics dynamics_;
  MomentumGlrConfig config_;
  bool friction_compensation_;
  double dt_;
  std::vector<std::vector<double>> weights_;  // per window, oldest sample first
  std::vector<double> norm2_;
  // Ring buffer of D over the longest window.
  std::vector<model::JointVector> ring_;
  std::vector<model::JointVector> q_hist_, theta_hist_;  // last m + 1 angles, for the averaged velocity
  std::size_t q_head_ = 0, q_filled_ = 0;
  std::size_t head_ = 0, filled_ = 0;
  bool initialized_ = false;
  double last_time_ = 0.0;
  model::JointVector last_q_, last_h_, i1_, d_, theta_, std_;
  model::JointMatrix last_m_;
  double g_ = 0.0;
  int best_window_ = 0;
  bool armed_ = false;
};

}  // namespace cdi::observer
