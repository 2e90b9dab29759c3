#pragma once
/// @file
/// Generalized-momentum observers of the external joint torque τ_e
/// (docs/theory/observers.md, paper §2.1–2.2). Eigen + cdi::model only.
///
/// With the observer's own model (hats) and p = M̂(q) q̇ (eq. 3), the known
/// part of ṗ is (eq. 4, and eq. 8 for the link side of a flexible arm)
///   β = τ + Ĉᵀ(q,q̇) q̇ − ĝ(q) − τ̂_f(q̇)            rigid: τ = motor torque
///   β = K̂(θ − q) + D̂(θ̇ − q̇) + Ĉᵀq̇ − ĝ − τ̂_f       flexible: elastic torque
/// (τ̂_f only with friction compensation on). Both observers are one form,
/// per joint, with e = p − p̂:
///   dp̂/dt = β + r,   r = K1 e + z,   ż = K2 e − K3 r
/// second order (the paper's r_new; the stable reading of eq. 10):
///   r/τ_e = (K1 s + K2) / (s² + (K1 + K3) s + K2)     (eq. 12)
/// first order (De Luca & Mattone, the paper's r_old): K1 = K_O, K2 = K3 = 0:
///   r = K_O [p − p(0) − ∫(β + r)],   r/τ_e = K_O / (s + K_O)
///
/// Discretization (stated and tested). Between samples k−1 and k:
///  1. the known impulse J_k = ∫β dt is taken exactly for the zero-order-held
///     motor torque (Δt·τ) and by the trapezoid rule for the state-dependent
///     rest h(q, q̇, θ, θ̇): (Δt/2)(h_{k−1} + h_k);
///  2. the innovation u_k = (p_k − p_{k−1} − J_k)/Δt is the interval mean of
///     τ_e (exactly, up to the trapezoid error);
///  3. the error dynamics x = (e, z), ẋ = A x + B u with
///     A = [[−K1, −1], [K2 − K3 K1, −K3]], B = (1, 0), are advanced by their
///     exact zero-order-hold discretization x_k = Φ x_{k−1} + Γ u_k,
///     Φ = e^{AΔt}, Γ = ∫₀^Δt e^{Aσ} dσ B (from one 3×3 matrix exponential);
///  4. r_k = K1 e_k + z_k.
/// Hence: for τ_e constant over each sample interval (a step at a sample
/// instant, in particular) r_k equals the continuous r(t_k) of eq. 12 to
/// rounding; otherwise r_k is the exact response to the interval means of
/// τ_e, and the trapezoid adds at most Δt²/12 · max|ḧ| to u (and, with DC gain
/// 1, to r). The discretization is stable for every stable gain set. A lost
/// sample simply makes Δt longer: Φ and Γ are recomputed for the true Δt.

#include <vector>

#include "cdi/model/arm.h"
#include "cdi/model/chain_dynamics.h"
#include "cdi/model/measured_state.h"
#include "cdi/model/types.h"

namespace cdi::observer {

/// The detector families (the number is observer_status_t.observer_kind).
/// kMomentumGlr is not a MomentumObserver: see momentum_glr.h; the peers
/// from the literature: sliding_mode_observer.h, kalman_momentum_observer.h.
enum class ObserverKind { kFirstOrder = 1, kSecondOrder = 2, kMomentumGlr = 3, kSlidingMode = 4, kKalman = 5 };

/// Diagonal gains, one entry per joint. First order: k1 = K_O, k2 = k3 = 0.
struct ObserverGains {
  ObserverKind kind = ObserverKind::kSecondOrder;
  model::JointVector k1;  ///< [1/s]
  model::JointVector k2;  ///< [1/s²]
  model::JointVector k3;  ///< [1/s]
};

class MomentumObserver {
 public:
  /// `model` is the observer's model (it may differ from the plant).
  /// @param model the observer's model of the arm
  /// @param gains the gains, one entry per joint in each of k1, k2, k3, for a stable observer
  /// @param friction_compensation true to subtract the model's friction from the known force
  /// @param nominal_period the expected sample period [s], > 0 (the first discretization)
  /// @throws std::invalid_argument if a gain vector's size is not n
  MomentumObserver(const model::Arm& model, const ObserverGains& gains, bool friction_compensation,
                   double nominal_period);

  /// Starts at sample x: p̂ = p(x), z = 0, r = 0.
  /// @param x the first measured sample
  void Reset(const model::MeasuredState& x);
  /// Advances to sample x (x.time > previous time); returns r_k [N·m].
  /// @param x the measured sample (time [s], q, q̇, motor torque; θ, θ̇ for a flexible arm), its
  ///   time after the previous sample's
  /// @returns r_k, size n [N·m]
  /// @throws std::invalid_argument if x.time does not increase
  const model::JointVector& Update(const model::MeasuredState& x);

  /// True after Reset.
  bool initialized() const { return initialized_; }
  /// The residual r of the last update [N·m], size n.
  const model::JointVector& residual() const { return r_; }
  /// The observer's gains.
  const ObserverGains& gains() const { return gains_; }
  /// The observer's model of the arm.
  const model::Arm& model() const { return model_; }

  /// p = M̂(q) q̇ [N·m·s].
  /// @param x the measured state (q, q̇)
  /// @returns p, size n
  model::JointVector Momentum(const model::MeasuredState& x) const;
  /// State-dependent known generalized force h (β without the held motor torque) [N·m].
  /// @param x the measured state
  /// @returns h, size n [N·m]
  model::JointVector KnownForce(const model::MeasuredState& x) const;

 private:
  void Discretize(double dt);

  model::Arm model_;
  // The model's dynamics with their workspace (chain_dynamics.h): evaluating
  // them changes only the workspace, hence mutable.
  mutable model::ChainDynamics dynamics_;
  ObserverGains gains_;
  bool friction_compensation_;
  double nominal_period_;
  bool initialized_ = false;
  double last_time_ = 0.0;
  double dt_ = -1.0;  // Δt the matrices below are for
  model::JointVector last_p_, last_h_, e_, z_, r_;
  // Per joint: Φ (2×2, row-major: phi_[4i..4i+3]) and Γ (2: gamma_[2i..2i+1]).
  std::vector<double> phi_, gamma_;
};

/// The known generalized force h of β that does not come from the held
/// motor torque (see above): Ĉᵀ(q,q̇)q̇ − ĝ(q) [− τ̂_f(q̇)] [+ K̂(θ − q) + D̂(θ̇ − q̇)
/// for a flexible arm] [N·m], on the model's chain dynamics (the planar arms
/// as chains: chain_dynamics.h). Shared by the observers and the GLR.
/// @param dynamics the model's dynamics (its workspace is used)
/// @param x the measured state (q, q̇, and θ, θ̇ for a flexible arm)
/// @param friction_compensation true to subtract the model's friction τ̂_f(q̇)
/// @returns h, size n [N·m]
model::JointVector KnownForce(model::ChainDynamics& dynamics, const model::MeasuredState& x,
                              bool friction_compensation);

/// ∫β over the interval that ends at sample x (step 1 of the
/// discretization above): Δt·τ for the held motor torque of a rigid arm
/// (exact) and the trapezoid (Δt/2)(h_prev + h) for the state-dependent
/// rest [N·m·s]. Shared by every detector.
/// @param model the observer's model (rigid or flexible)
/// @param x the sample that ends the interval (its held motor torque)
/// @param h_prev h at the previous sample [N·m], size n
/// @param h h at sample x [N·m], size n
/// @param dt the interval [s], > 0
/// @returns ∫β, size n [N·m·s]
inline model::JointVector KnownImpulse(const model::Arm& model, const model::MeasuredState& x,
                                       const model::JointVector& h_prev, const model::JointVector& h, double dt) {
  model::JointVector impulse = 0.5 * dt * (h_prev + h);
  if (!model.flexible()) impulse += dt * x.tau_motor;
  return impulse;
}

/// Analytic continuous step response of r to a unit step in τ_e for one joint
/// of the observer form above, at time t ≥ 0 after the step (for tests and
/// the reference).
/// @param k1 gain K1 [1/s]
/// @param k2 gain K2 [1/s²]
/// @param k3 gain K3 [1/s]
/// @param t time since the step [s], ≥ 0
/// @returns r(t) for a unit step [−]
double ContinuousStepResponse(double k1, double k2, double k3, double t);

}  // namespace cdi::observer
