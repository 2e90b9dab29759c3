#include "cdi/plant/sensor_model.h"

#include <cmath>

#include "cdi/common/config.h"

namespace cdi::plant {

using common::ConfigNode;
using model::JointVector;

SensorProfile LoadSensorProfile(const std::string& path) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  SensorProfile p;
  p.name = root.GetString("name");
  p.encoder_counts_per_rev = root.GetInt("encoder_counts_per_rev", 0, 1 << 30);
  p.position_noise_std = root.GetDouble("position_noise_std", 0.0, 1.0);
  p.velocity_by_difference = root.GetString("velocity", {"true", "difference"}) == "difference";
  p.velocity_noise_std = root.GetDouble("velocity_noise_std", 0.0, 10.0);
  root.Finish();
  return p;
}

Encoder::Encoder(const SensorProfile& profile, int num_joints, double control_period, std::uint64_t seed)
    : profile_(profile), period_(control_period), rng_(seed), previous_angle_(num_joints) {}

double Encoder::Quantize(double angle) const {
  if (profile_.encoder_counts_per_rev <= 0) return angle;
  const double count = 2.0 * M_PI / profile_.encoder_counts_per_rev;
  return std::round(angle / count) * count;
}

void Encoder::Measure(const JointVector& angle, const JointVector& velocity, JointVector* measured_angle,
                      JointVector* measured_velocity) {
  const Eigen::Index n = angle.size();
  measured_angle->resize(n);
  measured_velocity->resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double a = angle[i];
    if (profile_.position_noise_std > 0.0) a += profile_.position_noise_std * unit_normal_(rng_);
    (*measured_angle)[i] = Quantize(a);
  }
  if (profile_.velocity_by_difference) {
    // The first sample has no predecessor: report the true velocity once.
    *measured_velocity = has_previous_ ? JointVector((*measured_angle - previous_angle_) / period_) : velocity;
  } else {
    *measured_velocity = velocity;
    if (profile_.velocity_noise_std > 0.0) {
      for (Eigen::Index i = 0; i < n; ++i) {
        (*measured_velocity)[i] += profile_.velocity_noise_std * unit_normal_(rng_);
      }
    }
  }
  previous_angle_ = *measured_angle;
  has_previous_ = true;
}

}  // namespace cdi::plant
