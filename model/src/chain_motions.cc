#include "cdi/model/chain_motions.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cdi::model {
namespace {

bool Limited(const ChainJoint& j) { return j.lower > -1e299 && j.upper < 1e299; }

void Range(const ChainJoint& j, const ReachOptions& o, double* lo, double* hi) {
  if (Limited(j)) {
    const double margin = o.limit_margin * (j.upper - j.lower);
    *lo = j.lower + margin;
    *hi = j.upper - margin;
  } else {
    *lo = -o.unlimited_range;
    *hi = o.unlimited_range;
  }
}

}  // namespace

bool IsReachable(const ChainModel& model, ChainData& data, const JointVector& q, const ReachOptions& options) {
  const SerialChain& chain = model.chain();
  for (int i = 0; i < chain.num_joints(); ++i) {
    double lo = 0.0, hi = 0.0;
    Range(chain.joints[static_cast<std::size_t>(i)], options, &lo, &hi);
    if (!(q[i] >= lo && q[i] <= hi)) return false;
  }
  // The first link turns on the mount and sits where the mount puts it:
  // its spheres are not checked.
  for (int i = 1; i < chain.num_joints(); ++i) {
    const ChainJoint& j = chain.joints[static_cast<std::size_t>(i)];
    if (j.collision.empty() && i + 1 < chain.num_joints()) continue;
    const Eigen::Isometry3d pose = LinkPose(model, data, q, i);
    for (const CollisionSphere& s : j.collision) {
      if ((pose * s.center).z() - s.radius < options.floor_clearance) return false;
    }
    if (i + 1 == chain.num_joints() && (pose * chain.tool).translation().z() < options.floor_clearance) {
      return false;
    }
  }
  return true;
}

JointVector RandomReachableConfiguration(const ChainModel& model, ChainData& data, std::mt19937_64& rng,
                                         const ReachOptions& options) {
  const SerialChain& chain = model.chain();
  if (!(options.limit_margin >= 0.0 && options.limit_margin < 0.5)) {
    throw std::invalid_argument("ReachOptions.limit_margin must be in [0, 0.5)");
  }
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  JointVector q(chain.num_joints());
  for (int attempt = 0; attempt < options.max_tries; ++attempt) {
    for (int i = 0; i < chain.num_joints(); ++i) {
      double lo = 0.0, hi = 0.0;
      Range(chain.joints[static_cast<std::size_t>(i)], options, &lo, &hi);
      q[i] = lo + (hi - lo) * unit(rng);
    }
    if (IsReachable(model, data, q, options)) return q;
  }
  throw std::runtime_error("robot '" + chain.name + "': no configuration inside the limits and " +
                           std::to_string(options.floor_clearance) + " m above the floor in " +
                           std::to_string(options.max_tries) + " draws");
}

Trajectory RandomMinimumJerkMove(const ChainModel& model, ChainData& data, std::mt19937_64& rng,
                                 const ReachOptions& options, double speed_fraction, double min_move_time,
                                 double dwell) {
  if (!(speed_fraction > 0.0 && speed_fraction <= 1.0) || !(min_move_time > 0.0) || !(dwell >= 0.0)) {
    throw std::invalid_argument(
        "RandomMinimumJerkMove: expected speed_fraction in (0, 1], min_move_time > 0, dwell ≥ 0");
  }
  const SerialChain& chain = model.chain();
  constexpr int kPathChecks = 20;  // points of the straight joint-space path checked
  for (int attempt = 0; attempt < options.max_tries; ++attempt) {
    const JointVector a = RandomReachableConfiguration(model, data, rng, options);
    const JointVector b = RandomReachableConfiguration(model, data, rng, options);
    bool clear = true;
    for (int k = 1; k < kPathChecks && clear; ++k) {
      clear = IsReachable(model, data, a + (b - a) * (static_cast<double>(k) / kPathChecks), options);
    }
    if (!clear) continue;
    Trajectory t;
    t.kind = Trajectory::Kind::kMinimumJerk;
    t.q0 = a;
    t.q1 = b;
    t.dwell = dwell;
    t.move_time = min_move_time;
    for (int i = 0; i < chain.num_joints(); ++i) {
      const double limit = chain.joints[static_cast<std::size_t>(i)].velocity_limit;
      if (limit > 0.0) t.move_time = std::max(t.move_time, 1.875 * std::abs(b[i] - a[i]) / (speed_fraction * limit));
    }
    return t;
  }
  throw std::runtime_error("robot '" + chain.name + "': no pair of configurations joined by a clear path");
}

Trajectory RandomSinusoid(const ChainModel& model, ChainData& data, std::mt19937_64& rng, const ReachOptions& options,
                          double amplitude_fraction, double min_frequency, double max_frequency,
                          double speed_fraction) {
  if (!(amplitude_fraction > 0.0 && amplitude_fraction <= 0.5) || !(min_frequency > 0.0) ||
      !(max_frequency >= min_frequency) || !(speed_fraction > 0.0 && speed_fraction <= 1.0)) {
    throw std::invalid_argument(
        "RandomSinusoid: expected amplitude_fraction in (0, 0.5], 0 < min_frequency <= "
        "max_frequency, speed_fraction in (0, 1]");
  }
  const SerialChain& chain = model.chain();
  const int n = chain.num_joints();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Trajectory t;
  t.kind = Trajectory::Kind::kSinusoid;
  t.amplitude.resize(n);
  t.frequency.resize(n);
  for (int i = 0; i < n; ++i) {
    const ChainJoint& j = chain.joints[static_cast<std::size_t>(i)];
    double lo = 0.0, hi = 0.0;
    Range(j, options, &lo, &hi);
    t.frequency[i] = min_frequency + (max_frequency - min_frequency) * unit(rng);
    t.amplitude[i] = amplitude_fraction * (hi - lo);
    if (j.velocity_limit > 0.0) {
      t.amplitude[i] = std::min(t.amplitude[i], speed_fraction * j.velocity_limit / (2.0 * M_PI * t.frequency[i]));
    }
  }
  const double period = 1.0 / t.frequency.minCoeff();
  constexpr int kPathChecks = 40;  // points of the path checked over the longest period
  JointVector q, qd, qdd;
  for (int attempt = 0; attempt < options.max_tries; ++attempt) {
    t.q0 = RandomReachableConfiguration(model, data, rng, options);
    bool clear = true;
    for (int i = 0; i < n && clear; ++i) {  // each joint's extremes inside its range
      double lo = 0.0, hi = 0.0;
      Range(chain.joints[static_cast<std::size_t>(i)], options, &lo, &hi);
      clear = t.q0[i] - t.amplitude[i] >= lo && t.q0[i] + t.amplitude[i] <= hi;
    }
    for (int k = 1; k < kPathChecks && clear; ++k) {
      t.Evaluate(period * k / kPathChecks, &q, &qd, &qdd);
      clear = IsReachable(model, data, q, options);
    }
    if (clear) return t;
  }
  throw std::runtime_error("robot '" + chain.name + "': no centre whose sinusoid stays reachable");
}

}  // namespace cdi::model
