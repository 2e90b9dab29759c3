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
/// calibrated.
///
/// Sample times. On a uniform grid of the nominal period Δt₀ (every
/// interval within 1e-9 Δt₀ of it, over the window and the velocity
/// stencil's span before it) w, ‖w‖², c and the noise sums are the ones
/// computed once at construction, and so are g, θ̂ and their std, to the
/// bit. Otherwise (jittered or lost samples) GlrWindowSolver computes them
/// for that window from its samples' actual times t_m
/// (docs/theory/glr.md#non-uniform-sampling). With τ_m = t_m − t_newest
/// [s] and τ_c the last baseline sample's, the columns are 1, τ/Δt₀,
/// (τ/Δt₀)², s [s²] and, for each long interval (> `long_interval` and
/// > 1.5 Δt₀) that
/// ends at a window sample j, the nuisance pair [m ≥ j] and (τ_m − τ_j)₊/Δt₀;
/// (a ramp window with the trend also (τ/Δt₀)³/(L + W));
/// w [1/s²] is s's residual r against the others over ‖r‖², i.e. the last
/// row of (XᵀX)⁻¹Xᵀ (Σw = Σwτ = Σwτ² = 0 and Σws = 1 for those times, Σw = 0
/// on each nuisance column). c_l [s²·1/s² = −] follows from the recursion
///   I1_k = I1_{k−1} + KnownImpulse(h_{k−1}, h_k, Δt_k)   (h by the trapezoid),
///   D_k = D_{k−1} + ½ (M̂_k + M̂_{k−1})(q_k − q_{k−1}) − ½ Δt_k (I1_{k−1} + I1_k),
/// in which h_l enters I1 with ½Δt_l at sample l and with b_l = ½(Δt_l +
/// Δt_{l+1}) from l + 1 on, so that −∂D_m/∂h_l [s²] is ¼Δt_l² at m = l and
/// b_l (t_m − t_l) + ¼(Δt_l² − Δt_{l+1}²) for m > l:
///   c_l = ¼Δt_l² w_l + Σ_{m>l} w_m [b_l (τ_m − τ_l) + ¼(Δt_l² − Δt_{l+1}²)]
/// (Δt_l = t_l − t_{l−1}; on the grid Δt²(Σ_{m>l} w_m (m − l) + w_l/4)). The
/// velocity stencil a_l [1/s] of sample l is Known()'s on the actual times:
/// ±1/Δt_l (velocity_window 1: the sensor's velocity, taken as the
/// backward difference), ±1/(t_l − t_{l−m}) (order 1), or the derivative
/// at t_l of the quadratic through t_l, t_{l−m}, t_{l−2m} (order 2; h₁ =
/// t_l − t_{l−m}, h₂ = t_{l−m} − t_{l−2m}): (2h₁ + h₂)/(h₁(h₁ + h₂)),
/// −(h₁ + h₂)/(h₁h₂), h₁/(h₂(h₁ + h₂)); then e_i = Σ_l c_l a_{l,l−i} [1/s]
/// and the friction's extra term uses Σ_l c_l² ‖a_l‖² in place of ‖a‖² Σc².
/// Cost: O((L + W)·k²) per window and sample (k ≤ 5 + 2·kMaxLongIntervals
/// columns, Gram–Schmidt twice); on the grid O((L + W)·n) per window. The
/// figures for both shipped configurations: build/bench/cdi-bench-glr-times.
/// No allocation: every buffer is sized at construction for the longest
/// L + W of either bank.
/// Intervals: one up to `max_gap` is integrated over (D continues); a
/// longer one restarts the test (Reset). What an interval's integration
/// cannot know, the torque applied over it beyond the sample's own period,
/// is an error δI of ∫β that puts a ramp δI (t − t_j) into D from the
/// interval's end on (and the trapezoid's error a step): ≈ 400σ_D 10 ms
/// after a 30 ms gap on a moving arm, 8σ_D after one lost sample (the
/// table in docs/theory/glr.md). The nuisance pair of a long
/// interval makes the window blind to exactly that, at the cost of some of
/// its efficiency; a window holding more than kMaxLongIntervals long
/// intervals, or whose step they leave inestimable, is not tested.
/// armed() tells whether g came from at least one window.
/// Banks: the step windows above; the ramp windows (`ramp_windows`: s the
/// ramp column, the baseline with or without a cubic trend); the still
/// windows (`still_windows`: the ramp column over a long quadratic baseline,
/// tested only while every link angle has stayed within ±still_range/2 over
/// the window: at rest the model error is a constant torque the baseline
/// absorbs). g is the largest g_W over every tested window of every bank.
/// Velocity in β: the differenced encoder velocity is noise near rest
/// (σ_v ≈ 0.012 rad/s against the 0.01 rad/s of the Coulomb model's tanh),
/// so Coulomb friction would switch at random while the arm stands still;
/// `velocity_window` m averages the velocity over m samples (noise / m, lag
/// m/2 samples) for those terms.

#include <Eigen/Core>
#include <vector>

#include "cdi/model/arm.h"
#include "cdi/model/chain_dynamics.h"
#include "cdi/model/measured_state.h"
#include "cdi/model/types.h"

namespace cdi::observer {

/// The momentum balance of a flexible arm's test (MomentumGlrConfig::balance).
enum class GlrBalance {
  kLink,   ///< the links' momentum M̂(q) q̇
  kTotal,  ///< links and rotors, M̂(q) q̇ + B θ̇
};

struct MomentumGlrConfig {
  std::vector<int> windows{4, 8, 16, 32};  ///< W [samples], increasing
  int baseline = 48;                       ///< L [samples]
  double noise_std = 8.5e-6;               ///< σ of one encoder reading [rad]
  /// m [samples]: β's velocity terms (friction, Cᵀq̇, transmission damping)
  /// use (q_k − q_{k−m})/(t_k − t_{k−m}) (= mΔt on the grid) instead of the
  /// sample's velocity; 1 = as measured.
  int velocity_window = 1;
  /// 1: that average (lags by m/2 samples); 2: the second-order backward
  /// difference (3q_k − 4q_{k−m} + q_{k−2m})/(2mΔt) (on other times: the
  /// derivative at t_k of the quadratic through the three readings), exact
  /// for a quadratic q(t): no lag at a velocity reversal, noise ×1.6.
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
  double max_gap = 0.05;  ///< [s] the longest interval bridged; a longer one restarts the test (Reset)
  /// [s] an interval longer than this and than 1.5 nominal periods inside a
  /// window (up to max_gap: lost samples) gives the window two nuisance
  /// columns, an offset and a slope of D from the interval's end on: they
  /// absorb what its integration cannot know, the torque applied over it (a
  /// step of ∫β, a ramp in D) and the trapezoid's error (a step of D). At
  /// most GlrWindowSolver::kMaxLongIntervals per window; a window holding
  /// more is not tested. 0: every lost sample; the default 10 ms leaves a
  /// jittered recording's shorter intervals to the actual-time weights.
  double long_interval = 0.01;
  /// W [samples] of the ramp bank, increasing; empty: none. Each tests, over
  /// `ramp_baseline` + W samples with the quadratic baseline (and the
  /// trend, `ramp_trend`), for a ramp of τ_e that starts at the window's
  /// start τ_c: s_m = (τ_m − τ_c)³₊ / (6 (τ_newest − τ_c)), so that θ is the
  /// ramp's τ_e at the newest sample. g is the largest g_W of both banks.
  /// A torque that rises over 0.2–3 s (a person's push, a clamp) hardly moves
  /// the step windows (the baseline absorbs a constant torque, a step window
  /// sees only the ramp's slope over L + W samples); the ramp windows see
  /// its onset, as the step windows see a step's (docs/theory/glr.md#slow-contacts).
  std::vector<int> ramp_windows{};
  int ramp_baseline = 128;  ///< L [samples] of the ramp windows, ≥ 3
  /// True: the ramp windows' baseline also absorbs a linear trend of the
  /// torque over the window (a cubic column of D, (τ/Δt₀)³/(L + W)), so that
  /// only a ramp's onset (a change of slope), not the model error's drift
  /// over L + W samples of motion, moves θ̂. False: a constant torque only.
  bool ramp_trend = true;
  /// W [samples] of the still bank, increasing; empty: none. Ramp windows
  /// (θ the ramp's τ_e at the newest sample) over `still_baseline` + W
  /// samples with the quadratic baseline alone (a constant torque, no
  /// trend), tested only while the arm stands still: every link angle within
  /// ±still_range/2 of where it was when the last still period began, over
  /// all L + W samples of the window. At rest the model error is a constant
  /// torque (gravity, the friction's offset), which the baseline takes
  /// whole, so a window can reach back far enough to gather what a slow push
  /// adds over a few hundred milliseconds; on a moving arm the model error
  /// drifts, and those windows are not tested (docs/theory/glr.md#an-arm-that-holds-still).
  std::vector<int> still_windows{};
  int still_baseline = 384;  ///< L [samples] of the still windows, ≥ 3
  /// [rad] the still windows are tested while every link angle stays within
  /// ±still_range/2 of the angle at which the still period began; > 0.
  double still_range = 1e-3;
  /// Which momentum balance D integrates on a flexible arm (a rigid arm has
  /// one). kLink: the links', whose known force carries the transmission
  /// torque K(θ − q) + D(θ̇ − q̇) of both encoders. kTotal: links and rotors
  /// together, p = M̂(q) q̇ + B θ̇, ṗ = τ_m − ĝ + Ĉᵀq̇ − τ̂_f(q̇) − τ̂_fm(θ̇) + τ_e,
  /// in which the transmission torque cancels: ∫p ds = ∫M̂ dq + B θ needs
  /// positions only, and the elastic torque's noise (K√2σ per sample, twice
  /// integrated) leaves D (docs/theory/glr.md#the-total-momentum-of-a-flexible-arm).
  GlrBalance balance = GlrBalance::kLink;
  /// For tests: every window from its samples' times (the general path) even where they are
  /// uniform; the outputs then differ from the precomputed path's by rounding only.
  bool force_general_path = false;
};

/// What a window of the test is fitted for, at its start τ_c.
enum class GlrShape {
  kStep,  ///< a step of τ_e: s_m = ½ (τ_m − τ_c)²₊
  kRamp,  ///< a ramp of τ_e: s_m = (τ_m − τ_c)³₊ / (6 (τ_newest − τ_c)), θ its value at the newest sample
};

/// The column s_m of a window's fit.
/// @param shape step or ramp
/// @param tau τ_m, the sample's time relative to the newest sample [s], ≤ 0
/// @param tc τ_c, the window's start (the last baseline sample's time) [s], < 0
/// @returns s_m [s²]
inline double GlrShapeColumn(GlrShape shape, double tau, double tc) {
  if (!(tau > tc)) return 0.0;
  const double d = tau - tc;
  return shape == GlrShape::kStep ? 0.5 * d * d : d * d * d / (6.0 * -tc);
}

/// A window's sums from its samples' times (the general path of MomentumGlr;
/// see the file comment for the equations).
struct GlrWindowSums {
  double norm2 = 0.0;  ///< Σ_m w_m² [1/s⁴]
  /// Σ w e [1/s³], Σ w c [1/s²], Σ e² [1/s²], Σ e c [1/s], Σ c² [−] (the covariance's noise sums)
  double we = 0.0, wc = 0.0, ee = 0.0, ec = 0.0, cc = 0.0;
  double stencil_norm2 = 0.0;  ///< Σ_l c_l² ‖a_l‖² / Σ_l c_l² [1/s²] (uniform: Σ a_s²)
};

/// The samples the velocity stencil reaches back from the sample it is for:
/// 1 for velocity_window 1 (the sensor's backward difference), else
/// velocity_order × velocity_window.
/// @param velocity_window m [samples], ≥ 1
/// @param velocity_order 1 or 2
/// @returns the span [samples], ≥ 1
int GlrStencilSpan(int velocity_window, int velocity_order);

/// One window of the test for its samples' actual times (the general path
/// of MomentumGlr; the equations in the file comment): w, c, e and the
/// noise sums. w is s orthogonalized against the fit's other columns
/// (modified Gram–Schmidt, twice), w = r/‖r‖², which is the last row of
/// (XᵀX)⁻¹Xᵀ. The buffers are sized at construction: Solve allocates nothing.
class GlrWindowSolver {
 public:
  /// Long intervals a window may hold (two nuisance columns each); a window
  /// with more is not tested.
  static constexpr int kMaxLongIntervals = 2;

  GlrWindowSolver() = default;
  /// @param config baseline, windows, ramp and still windows (the longest L + W sizes the buffers), velocity
  ///   stencil and long_interval
  /// @param nominal_period Δt₀ [s], the unit of τ in the fit's columns, > 0
  GlrWindowSolver(const MomentumGlrConfig& config, double nominal_period);

  /// Solves the window of n samples whose times (and the stencil span's
  /// before them) are tau.
  /// @param tau the samples' times relative to the newest (0), oldest first [s]: the stencil's span
  ///   (GlrStencilSpan) before the window, then the window's n samples; size ≥ span + n, increasing
  /// @param n L + W [samples], in (baseline, L + W_max]
  /// @returns false if the window cannot estimate θ: more than kMaxLongIntervals long intervals, or
  ///   s in the span of the other columns (a long interval that leaves no sample after the step)
  bool Solve(Eigen::Ref<const Eigen::VectorXd> tau, int n) { return Solve(tau, n, baseline_, GlrShape::kStep); }
  /// The same for any window of the test.
  /// @param tau as above
  /// @param n L + W [samples], in (baseline, the longest window's L + W]
  /// @param baseline L [samples] of that window
  /// @param shape what the window is fitted for
  /// @returns as above
  bool Solve(Eigen::Ref<const Eigen::VectorXd> tau, int n, int baseline, GlrShape shape) {
    return Solve(tau, n, baseline, shape, shape == GlrShape::kRamp && ramp_trend_);
  }
  /// The same with the trend column chosen by the caller.
  /// @param tau as above
  /// @param n as above
  /// @param baseline as above
  /// @param shape as above
  /// @param trend true to fit the cubic trend column (τ/Δt₀)³/(L + W) as well
  /// @returns as above
  bool Solve(Eigen::Ref<const Eigen::VectorXd> tau, int n, int baseline, GlrShape shape, bool trend);

  /// w_m of the last Solve, m = 0 … n − 1 (entries beyond n are stale) [1/s²].
  const Eigen::VectorXd& weights() const { return w_; }
  /// c_l of the last Solve, l = 0 … n − 1 [−].
  const Eigen::VectorXd& impulse_weights() const { return c_; }
  /// e_i of the last Solve, noise sample i = −span … n − 1 at index i + span [1/s].
  const Eigen::VectorXd& stencil_weights() const { return e_; }
  /// Σw² and the noise sums of the last Solve.
  const GlrWindowSums& sums() const { return sums_; }
  /// The nuisance columns the last Solve fitted (0 … 2 kMaxLongIntervals).
  int nuisance_columns() const { return nuisance_; }

 private:
  int baseline_ = 0, velocity_window_ = 1, velocity_order_ = 1, span_ = 1;
  double dt_ = 0.0, long_interval_ = 0.0;
  bool ramp_trend_ = false;
  Eigen::MatrixXd q_;  // the fit's columns over the window, orthonormalized in place
  Eigen::VectorXd w_, c_, e_;
  GlrWindowSums sums_;
  int nuisance_ = 0;
};

class MomentumGlr {
 public:
  /// @param model the detector's model of the arm (it may differ from the plant)
  /// @param config windows, baseline, noise and velocity estimate of the test
  /// @param friction_compensation true to subtract the model's friction from the known force
  /// @param nominal_period the sample period the windows are counted in [s], > 0
  /// @throws std::invalid_argument if there is no window (step, ramp or still), the windows are not
  ///   increasing and ≥ 1 sample, a baseline < 3, noise_std ≤ 0, max_gap < 0, still_range ≤ 0, or
  ///   the velocity window or order is out of range
  MomentumGlr(const model::Arm& model, const MomentumGlrConfig& config, bool friction_compensation,
              double nominal_period);

  /// Starts at sample x (D = 0, empty window).
  /// @param x the first measured sample
  void Reset(const model::MeasuredState& x);
  /// Advances to sample x; returns g (0 until L + W_min samples are in). An
  /// interval longer than both max_gap and the nominal period restarts the
  /// test at x (Reset); any other is integrated over.
  /// @param x the measured sample (time [s], q, q̇, motor torque; θ, θ̇ for a flexible arm), its
  ///   time after the previous sample's
  /// @returns the statistic g [−], ≥ 0
  /// @throws std::invalid_argument if x.time does not increase
  double Update(const model::MeasuredState& x);

  /// True when the last update computed g from at least one full window
  /// (L + W_min samples since the last Reset, the reset sample included):
  /// only then can g exceed a threshold. False after Reset (and so after an
  /// interval longer than max_gap) until the shortest window is full again.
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
  /// What that window is fitted for (a step when g = 0; a still window is a ramp).
  GlrShape window_shape() const { return best_shape_; }
  /// True when the window that gave g is one of the still bank's.
  bool still_window() const { return best_still_; }
  /// Samples, up to the newest, over which every link angle has stayed within
  /// ±still_range/2 of the first of them (≥ 1 once started).
  std::size_t still_samples() const { return still_run_; }
  /// Current scale of each link encoder's noise variance (≥ 1; see
  /// noise_tracking_time), and of each motor encoder's (flexible arms).
  model::JointVector noise_scale() const { return link_noise_.cwiseMax(1.0); }
  /// The same for each motor encoder (flexible arms; ≥ 1).
  model::JointVector motor_noise_scale() const { return motor_noise_.cwiseMax(1.0); }
  /// D at the last sample [N·m·s²] (for tests).
  const model::JointVector& integrated_balance() const { return d_; }
  /// Σ_m w_m² and Σ_m w_m s_m (= 1) of window i, for tests.
  /// @param i window index, 0-based, in [0, number of windows): `windows`, `ramp_windows`, then
  ///   `still_windows`
  /// @returns Σ_m w_m² [−]
  double weight_norm2(std::size_t i) const { return norm2_[i]; }
  /// @param i window index, 0-based, in [0, number of windows): `windows`, `ramp_windows`, then
  ///   `still_windows`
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
  // The motor friction's slope ∂τ̂_fm/∂θ̇ per joint at the motor velocity
  // Known() last used (the total balance; zero otherwise).
  model::JointVector MotorNoiseGain() const;
  // β's known force (without the held motor torque) at the state s whose
  // velocities are the ones the test uses.
  model::JointVector KnownAt(const model::MeasuredState& s);
  // Updates the running noise estimate with reading x.
  void TrackNoise(const model::MeasuredState& x);

  // Per window, the sums the covariance needs (see the file comment), on the
  // uniform grid.
  struct NoiseSums {
    double we = 0.0, wc = 0.0, ee = 0.0, ec = 0.0, cc = 0.0;
  };
  std::vector<NoiseSums> noise_sums_;
  // The sample times: the interval that ended at each of the last L + W_max
  // + span samples (ring, newest at dt_head_ − 1), and how many consecutive
  // intervals up to the newest are the nominal period (at most
  // uniform_cap_; Reset counts the time before it as uniform).
  std::vector<double> dt_ring_;
  std::size_t dt_head_ = 0, uniform_run_ = 0, uniform_cap_ = 0;
  int span_ = 1;  // GlrStencilSpan of the configuration
  // The general path: the ring's times τ (newest 0, last) and the solver.
  Eigen::VectorXd tau_;
  GlrWindowSolver solver_;
  std::vector<model::JointVector> slope_ring_;        // NoiseGain() per sample, beside ring_
  std::vector<model::JointVector> motor_slope_ring_;  // MotorNoiseGain() per sample
  bool total_ = false;                                // the total balance on a flexible arm
  model::JointVector rotor_inertia_;                  // B per joint (flexible)
  double stencil_norm2_ = 0.0;                        // Σ a_s² of the velocity stencil [1/s²]
  model::JointVector stiffness_, damping_;            // K, D per joint (flexible; zero for a rigid arm)
  model::JointVector velocity_used_, motor_velocity_used_;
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
  // The windows: `windows` (steps) in order, then `ramp_windows`, then
  // `still_windows`; order_ lists them by L + W, shortest first (the scan
  // extends the slope's max).
  struct Window {
    int baseline;
    int length;
    GlrShape shape;
    bool trend;  // the cubic trend column in the baseline
    bool still;  // tested only while the arm stands still
  };
  std::vector<Window> windows_;
  std::vector<std::size_t> order_;
  std::vector<std::vector<double>> weights_;  // per window, oldest sample first
  std::vector<double> norm2_;
  // Ring buffer of D over the longest window.
  std::vector<model::JointVector> ring_;
  std::vector<model::JointVector> q_hist_, theta_hist_;  // last m + 1 angles, for the averaged velocity
  std::size_t q_head_ = 0, q_filled_ = 0;
  std::size_t head_ = 0, filled_ = 0;
  bool initialized_ = false;
  double last_time_ = 0.0;
  model::JointVector last_q_, last_theta_, last_h_, i1_, d_, theta_, std_;
  model::JointMatrix last_m_;
  double g_ = 0.0;
  int best_window_ = 0;
  GlrShape best_shape_ = GlrShape::kStep;
  bool best_still_ = false;
  bool armed_ = false;
  // The still period: the link angles it began at, and its length in samples.
  model::JointVector still_anchor_;
  std::size_t still_run_ = 0;
};

}  // namespace cdi::observer
