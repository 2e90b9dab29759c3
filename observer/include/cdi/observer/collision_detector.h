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
/// most distal joint seen outside during the same contact episode (until the
/// contact first clears); `latch_link` keeps the first answer.

#include "cdi/model/arm_model.h"
#include "cdi/model/types.h"

namespace cdi {

struct Detection {
  bool contact = false;
  int contact_link = -1;        ///< 0-based, −1 = none
  bool collision = false;
  int collision_link = -1;      ///< 0-based, −1 = none (refined during the episode)
  int latch_link = -1;          ///< link named at the latch sample (eq. 14 there)
  bool episode_open = false;    ///< the latching contact has not cleared yet
  double collision_time = -1.0; ///< [s]
  JointVector collision_residual; ///< r at the latch [N·m]
  Eigen::Vector2d force_estimate{0, 0}; ///< at the latch [N], world frame
  JointVector first_exit_time;  ///< per joint [s], −1 = never
  Eigen::Array<bool, Eigen::Dynamic, 1, 0, kMaxJoints, 1> outside;
};

class CollisionDetector {
 public:
  explicit CollisionDetector(int num_joints);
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
  bool Update(double t, const JointVector& r, const JointVector& lower, const JointVector& upper,
              bool joint_alarm = false, double band_sigmas = 0.0);
  /// |z| from which a joint test names a joint's link (two-sided 0.27 %
  /// under noise alone for each decision).
  static constexpr double kJointIsolationZ = 3.0;
  /// Clears the latched collision (contact tracking goes on).
  void Reset();
  /// Ignores the band until time `until` [s] (e.g. while a restarted
  /// observer settles): nothing is outside, nothing latches.
  void HoldOff(double until) { hold_off_until_ = until; }
  const Detection& detection() const { return d_; }
  Detection& mutable_detection() { return d_; }

 private:
  Detection d_;
  double hold_off_until_ = -1.0;
};

/// Least-squares force F (world, planar) at the distal end of `link` that
/// explains r = Jᵀ(q) F (identification, past the paper).
Eigen::Vector2d EstimateDistalForce(const ArmModel& model, const JointVector& q, int link,
                                    const JointVector& r);

}  // namespace cdi
