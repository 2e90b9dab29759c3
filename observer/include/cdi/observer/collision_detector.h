#pragma once
/// @file
/// Contact, collision and isolation (paper eqs. 13–14, docs/theory/isolation.md).
///  - contact: some residual is outside its band now (clears itself);
///  - collision: latched at the first contact with its time, isolated link
///    and residual; cleared only by Reset() (an operator's RESET message).
/// Isolation: a force on link i gives τ_e,j = 0 for j > i, so the collided
/// link is the most distal joint whose residual is outside its band (all
/// joints beyond it are inside by construction). The residuals of different
/// joints rise at different speeds (case B: τ_e,1 > τ_e,2 crosses first), so
/// eq. 14 at the very first sample can name a link too proximal. cdi latches
/// the time and a first link at the first exit, then refines the link to the
/// most distal joint seen outside during the same contact episode
/// (IsolationOptions say for how long in a row, and when the episode ends);
/// `latch_link` keeps the first answer.

#include <algorithm>
#include <optional>

#include "cdi/model/arm.h"
#include "cdi/model/chain_dynamics.h"
#include "cdi/model/types.h"

namespace cdi::observer {

struct Detection {
  bool contact = false;
  /// The sample could have raised a contact: no hold-off, and every joint's
  /// band finite (a threshold before its settle time, or a GLR before its
  /// shortest window is full, has an infinite band: nothing can be outside).
  bool armed = false;
  std::optional<int> contact_link;  ///< 0-based; empty without contact on this sample
  bool collision = false;
  std::optional<int> collision_link;  ///< 0-based, refined during the episode; empty while nothing is latched
  std::optional<int> latch_link;      ///< link named at the latch sample (eq. 14 there); empty while nothing is latched
  bool episode_open = false;          ///< the latching contact has not cleared yet
  std::optional<double> collision_time;     ///< latch time [s]; empty while nothing is latched
  model::JointVector collision_residual;    ///< r at the latch [N·m]
  Eigen::Vector3d force_estimate{0, 0, 0};  ///< at the latch [N], world frame (EstimateDistalForce)
  model::JointVector first_exit_time;       ///< per joint [s], −1 = never
  Eigen::Array<bool, Eigen::Dynamic, 1, 0, model::kMaxJoints, 1> outside;
};

/// How the link named at the latch is refined during the contact episode.
/// The defaults are eq. 14 on every sample of the episode, which ends at the
/// first sample without contact. On an arm with many joints, a residual that
/// has just crossed its band's edge chatters across it with the noise, and
/// some distal joint is outside for a sample by chance: there a joint counts
/// only after `refine_persistence_samples` samples outside in a row (band
/// exits only: a joint test's z, computed from an estimate smoothed over its
/// windows, names the link at the latch only), and the episode ends after
/// `episode_gap_samples` samples without contact.
struct IsolationOptions {
  int refine_persistence_samples = 1;  ///< [samples], ≥ 1
  int episode_gap_samples = 1;         ///< [samples], ≥ 1
};

class CollisionDetector {
 public:
  /// A detector with no contact and nothing latched.
  /// @param num_joints n, in [1, kMaxJoints]
  /// @param options how the latched link is refined during the episode
  explicit CollisionDetector(int num_joints, const IsolationOptions& options = {});
  /// Evaluates one sample; returns true when a collision latches now.
  /// `joint_alarm`: a joint test (the GLR) fired; contact then even if no
  /// single joint is outside its band. Its link, while no joint is outside
  /// (eq. 14 as a test): a contact on link i leaves τ_e,j = 0 for every
  /// j > i, and with the estimate's covariance Σ the generalized likelihood
  /// ratio for τ_e,j ≠ 0 (the other joints free) is z_j² = r_j²/Σ_jj, so the
  /// link is the most distal joint with |z_j| ≥ kJointIsolationZ, else the
  /// first link (no torque beyond it is significant). `band_sigmas` is the
  /// band's half-width in standard deviations of r (√joint_limit for the
  /// GLR), which turns an excursion in band units into z.
  /// @param t sample time [s], increasing
  /// @param r residual r, size n [N·m]
  /// @param lower lower band edge per joint, size n [N·m]
  /// @param upper upper band edge per joint, size n [N·m]
  /// @param joint_alarm true if a joint test fired on this sample
  /// @param band_sigmas the band's half-width in standard deviations of r [−]; 0: no joint test z
  /// @returns true on the sample a collision latches, false otherwise
  bool Update(double t, const model::JointVector& r, const model::JointVector& lower, const model::JointVector& upper,
              bool joint_alarm = false, double band_sigmas = 0.0);
  /// |z| from which a joint test names a joint's link (two-sided 0.27 %
  /// under noise alone for each decision).
  static constexpr double kJointIsolationZ = 3.0;
  /// Clears the latched collision (contact tracking goes on).
  void Reset();
  /// Ignores the band until time `until` [s] (e.g. while a restarted
  /// observer settles): nothing is outside, nothing latches. A hold-off
  /// already in force that ends later is kept.
  /// @param until time until which the band is ignored [s]
  void HoldOff(double until) { hold_off_until_ = std::max(hold_off_until_, until); }
  /// What the detector holds: contact, latched collision, its link and time.
  const Detection& detection() const { return d_; }
  /// The same, to be changed (the force estimate is filled in by the caller).
  Detection& mutable_detection() { return d_; }

 private:
  Detection d_;
  IsolationOptions options_;
  double hold_off_until_ = -1.0;
  Eigen::Array<int, Eigen::Dynamic, 1, 0, model::kMaxJoints, 1> persistence_;  // outside, samples in a row
  int clear_samples_ = 0;                                                      // without contact, in a row
};

/// The point of link `link` at which EstimateDistalForce places the force,
/// in the link frame [m]: the next joint's origin, or the tool point for the
/// last link (a planar arm: the link's distal end, (length, 0, 0)).
/// @param chain the chain the link belongs to
/// @param link the link, 0-based, in [0, n)
/// @returns the point in the link frame [m]
/// @throws std::out_of_range if `link` is not in [0, n)
Eigen::Vector3d DistalPoint(const model::SerialChain& chain, int link);

/// The force F [N] (world axes) at the distal point of `link` that best
/// explains the residual, r = Jᵀ(q) F: the minimum-norm least-squares
/// solution (past the paper, which isolates but does not estimate).
///
/// What the residual can tell: only τ_e = Jᵀ F is observed. The joints up
/// to `link` give link + 1 equations in the 3 components of F, and a
/// component of F that turns none of those joints (the null space of Jᵀ,
/// e.g. along a line through every proximal axis) cannot be seen: the
/// estimate is the observable part, its unobservable part is set to zero.
/// The contact point is not observed either; a force elsewhere on the link
/// gives the force that would produce the same joint torques at the distal
/// point. A planar arm's estimate lies in its plane (z = 0).
/// @param dynamics the detector's model (its workspace is used; no allocation)
/// @param q joint positions [rad]
/// @param link 0-based isolated link
/// @param r residual [N·m]
/// @throws std::out_of_range if `link` is not a link of the arm
/// @returns F in world axes [N]
Eigen::Vector3d EstimateDistalForce(model::ChainDynamics& dynamics, const model::JointVector& q, int link,
                                    const model::JointVector& r);

}  // namespace cdi::observer
