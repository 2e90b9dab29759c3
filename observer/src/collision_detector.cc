#include "cdi/observer/collision_detector.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "cdi/model/arm_dynamics.h"

namespace cdi::observer {

using model::ChainDynamics;
using model::JointVector;
using model::kMaxJoints;
using model::SerialChain;
using model::SpatialPointJacobian;

CollisionDetector::CollisionDetector(int n, const IsolationOptions& options) : options_(options) {
  d_.collision_residual = JointVector::Zero(n);
  d_.first_exit_time = JointVector::Constant(n, -1.0);
  d_.outside.setConstant(n, false);
  persistence_ = Eigen::Array<int, Eigen::Dynamic, 1, 0, kMaxJoints, 1>::Zero(n);
}

bool CollisionDetector::Update(double t, const JointVector& r, const JointVector& lower, const JointVector& upper,
                               bool joint_alarm, double band_sigmas) {
  d_.contact_link.reset();
  d_.armed = !(t < hold_off_until_) && (upper - lower).allFinite();
  if (t < hold_off_until_) {
    d_.outside.setConstant(r.size(), false);
    persistence_.setZero();
    d_.contact = false;
    return false;
  }
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    d_.outside[i] = r[i] < lower[i] || r[i] > upper[i];
    if (d_.outside[i]) {
      d_.contact_link = static_cast<int>(i);  // the last one is the most distal
      if (d_.first_exit_time[i] < 0.0) d_.first_exit_time[i] = t;
    }
  }
  if (joint_alarm && !d_.contact_link) {
    d_.contact_link = 0;
    for (Eigen::Index i = 0; i < r.size(); ++i) {
      const double mid = 0.5 * (lower[i] + upper[i]), half = 0.5 * (upper[i] - lower[i]);
      const double z = half > 0.0 ? band_sigmas * std::abs(r[i] - mid) / half : 0.0;
      if (z >= kJointIsolationZ) d_.contact_link = static_cast<int>(i);  // the last one is the most distal
    }
  }
  d_.contact = d_.contact_link.has_value();
  for (Eigen::Index i = 0; i < r.size(); ++i) persistence_[i] = d_.outside[i] ? persistence_[i] + 1 : 0;
  clear_samples_ = d_.contact ? 0 : clear_samples_ + 1;
  if (d_.collision) {
    if (clear_samples_ >= options_.episode_gap_samples) d_.episode_open = false;
    if (!d_.episode_open) return false;
    if (options_.refine_persistence_samples <= 1) {
      if (d_.contact_link) d_.collision_link = std::max(*d_.collision_link, *d_.contact_link);
    } else {
      for (Eigen::Index i = 0; i < r.size(); ++i) {
        if (persistence_[i] >= options_.refine_persistence_samples) {
          d_.collision_link = std::max(*d_.collision_link, static_cast<int>(i));
        }
      }
    }
    return false;
  }
  if (!d_.contact) return false;
  d_.collision = true;
  d_.episode_open = true;
  d_.collision_link = d_.latch_link = d_.contact_link;
  d_.collision_time = t;
  d_.collision_residual = r;
  return true;
}

void CollisionDetector::Reset() {
  d_.collision = false;
  d_.collision_link.reset();
  d_.latch_link.reset();
  d_.episode_open = false;
  d_.collision_time.reset();
  d_.first_exit_time.setConstant(-1.0);
}

Eigen::Vector3d DistalPoint(const SerialChain& chain, int link) {
  if (link < 0 || link >= chain.num_joints()) {
    throw std::out_of_range("DistalPoint: link " + std::to_string(link + 1) + " of an arm with " +
                            std::to_string(chain.num_joints()) + " links");
  }
  return link + 1 < chain.num_joints() ? chain.joints[static_cast<std::size_t>(link + 1)].origin.translation()
                                       : chain.tool.translation();
}

Eigen::Vector3d EstimateDistalForce(ChainDynamics& dynamics, const JointVector& q, int link, const JointVector& r) {
  const SpatialPointJacobian j = dynamics.PointJacobian(q, link, DistalPoint(dynamics.chain(), link));
  if (dynamics.planar()) {
    // Minimum-norm least squares of Jᵀ F = r in the plane.
    const Eigen::Matrix<double, Eigen::Dynamic, 2, 0, kMaxJoints, 2> jt = j.topRows<2>().transpose();
    const Eigen::Vector2d f = jt.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(r);
    return {f.x(), f.y(), 0.0};
  }
  const Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxJoints, 3> jt = j.transpose();
  return jt.jacobiSvd(Eigen::ComputeFullU | Eigen::ComputeFullV).solve(r);
}

}  // namespace cdi::observer
