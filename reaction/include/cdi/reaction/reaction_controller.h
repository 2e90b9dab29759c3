#pragma once
/// @file
/// The reaction controller: tracking plus a mode state machine
/// (docs/theory/reaction.md, paper §3, eq. 16).
///
///   TRACKING ──collision──▶ REFLEX ──every r in band──▶ POST_REFLEX_HOLD ──resume──▶ TRACKING
///            ──collision──▶ STOP            (strategy stop)
///            ──collision──▶ ZERO_GRAVITY    (strategy zero_gravity)
///   any ──observer silent/stale──▶ SAFE_STOP
///
/// Laws (hats: the controller's model):
///  - reflex, eq. 16:   τ = Kp (r − r0) + ĝ(q) + τ̂_f(q̇). With τ_e = Jᵀ F the
///    force *on* the robot, M q̈ + C q̇ ≈ (1 + Kp) τ_e: Kp > 0 drives the arm
///    along the external torque, away from the obstacle (the paper's eq. 17
///    writes (Kp − 1), which fits the opposite sign convention).
///  - hold (post-reflex, stop, safe stop): gravity compensation plus a damped
///    spring to the configuration q_h where the mode began:
///    τ = ĝ(q) + Kp_h (q_h − q) − Kd_h q̇; flexible arm: on the motor side,
///    τ = ĝ(q) + Kp_h (θ_h − θ) − Kd_h θ̇, θ_h = q_h + K⁻¹ ĝ(q_h).
///  - zero gravity: τ = ĝ(q) + τ̂_f(q̇).
/// The reflex ends when every residual is back in its band, which happens
/// while the contact force is still just below what the band can see; the
/// hold target then lies `post_reflex_retreat` further along the escape
/// direction (q_exit − q_entry), so the arm actually leaves the contact.
/// Eigen only; no LCM.

#include <cstdint>
#include <optional>
#include <string>

#include "cdi/reaction/tracking_controller.h"

namespace cdi::reaction {

enum class ReactionMode : std::int8_t {
  kTracking = 0,
  kReflex = 1,
  kPostReflexHold = 2,
  kStop = 3,
  kZeroGravity = 4,
  kSafeStop = 5
};
enum class ReactionStrategy : std::int8_t { kNone = 0, kReflex = 1, kStop = 2, kZeroGravity = 3 };
enum class SwitchCause : std::int8_t {
  kNone = 0,
  kCollision = 1,
  kResidualInBand = 2,
  kResume = 3,
  kObserverTimeout = 4,
  kStateTimeout = 5
};

struct ReactionConfig {
  ReactionStrategy strategy = ReactionStrategy::kReflex;
  model::JointVector reflex_kp;      ///< eq. 16 Kp [−]
  model::JointVector hold_kp;        ///< [N·m/rad]
  model::JointVector hold_kd;        ///< [N·m·s/rad]
  double post_reflex_retreat = 0.0;  ///< [rad], along the escape direction
};

/// Reads a reaction config (config/controllers/reaction_*.yaml): strategy,
/// reflex and hold gains, retreat.
/// @param path the YAML file
/// @param num_joints n, the size of every per-joint gain
/// @returns the config
/// @throws ConfigError naming file, key, value and expectation on a bad, missing or unknown key
ReactionConfig LoadReactionConfig(const std::string& path, int num_joints);
/// The strategy's name as a config writes it.
/// @param s the strategy
/// @returns "none", "reflex", "stop" or "zero_gravity"
const char* StrategyName(ReactionStrategy s);
/// The mode's name as logs and messages show it.
/// @param m the mode
/// @returns its lowercase name ("tracking", "reflex", ...)
const char* ModeName(ReactionMode m);

/// What the controller needs from the observer for one step.
struct ObserverView {
  bool collision = false;           ///< latched collision
  model::JointVector r;             ///< residual [N·m]
  model::JointVector r0;            ///< threshold centre r0 [N·m] (eq. 16)
  model::JointVector lower, upper;  ///< band [N·m]
};

class ReactionController {
 public:
  /// Uses the tracking controller's model for ĝ and τ̂_f.
  /// @param tracking the tracking controller (copied: its model, trajectory and gains)
  /// @param config the strategy and its gains, each of size n
  ReactionController(const TrackingController& tracking, const ReactionConfig& config);

  /// Motor torque for state x given the observer's view of the same step;
  /// switches mode first when a transition fires.
  /// @param x the measured sample (time [s], q, q̇; θ, θ̇ for a flexible arm)
  /// @param obs the observer's collision, residual and band for the same step
  /// @returns the motor torque, size n [N·m], saturated
  model::JointVector Compute(const model::MeasuredState& x, const ObserverView& obs);
  /// Torque without observer input (tracking before any status, or hold).
  /// @param x the measured sample (time [s], q, q̇; θ, θ̇ for a flexible arm)
  /// @returns the motor torque, size n [N·m], saturated
  model::JointVector ComputeWithoutObserver(const model::MeasuredState& x);
  /// An operator's RESUME: from POST_REFLEX_HOLD back to tracking, the
  /// trajectory shifted so that it continues from where the arm is.
  /// @param x the measured sample (time [s], q, q̇; θ, θ̇ for a flexible arm)
  void Resume(const model::MeasuredState& x);
  /// Watchdog: hold where the arm is, permanently.
  /// @param x the measured sample (time [s], q, q̇; θ, θ̇ for a flexible arm)
  /// @param cause why (observer or state timeout)
  void SafeStop(const model::MeasuredState& x, SwitchCause cause);

  /// The current mode.
  ReactionMode mode() const { return mode_; }
  /// Number of mode switches so far.
  int num_switches() const { return switches_; }
  /// Time of the last switch [s]; empty before any.
  std::optional<double> last_switch_time() const { return last_switch_time_; }
  /// The mode the last switch left.
  ReactionMode last_from() const { return last_from_; }
  /// The cause of the last switch.
  SwitchCause last_cause() const { return last_cause_; }
  /// The reaction's configuration.
  const ReactionConfig& config() const { return config_; }
  /// Reference at time t (with the resume offset) [rad], [rad/s].
  /// @param t time [s]
  /// @param q written: reference positions [rad], size n; not null
  /// @param qd written: reference velocities [rad/s], size n; not null
  void Reference(double t, model::JointVector* q, model::JointVector* qd) const;

 private:
  void Switch(ReactionMode to, const model::MeasuredState& x, SwitchCause cause);
  model::JointVector Hold(const model::MeasuredState& x) const;

  model::Arm model_;
  TrackingController tracking_;
  ReactionConfig config_;
  ReactionMode mode_ = ReactionMode::kTracking;
  int switches_ = 0;
  std::optional<double> last_switch_time_;
  ReactionMode last_from_ = ReactionMode::kTracking;
  SwitchCause last_cause_ = SwitchCause::kNone;
  model::JointVector q_hold_, theta_hold_, q_reflex_entry_;
  model::JointVector resume_offset_;
  double resume_time_offset_ = 0.0;
};

}  // namespace cdi::reaction
