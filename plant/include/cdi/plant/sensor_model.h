#pragma once
/// @file
/// What the encoders report: optional quantization, seeded white noise, and
/// velocity either true (plus noise) or by backward difference of the
/// measured angle over one control period.

#include <random>
#include <string>

#include "cdi/model/types.h"

namespace cdi {

struct SensorProfile {
  std::string name = "ideal";
  int encoder_counts_per_rev = 0;    ///< 0 = no quantization
  double position_noise_std = 0.0;   ///< [rad]
  bool velocity_by_difference = false;
  double velocity_noise_std = 0.0;   ///< [rad/s] (true-velocity mode only)

  bool ideal() const {
    return encoder_counts_per_rev == 0 && position_noise_std == 0.0 && !velocity_by_difference &&
           velocity_noise_std == 0.0;
  }
};

/// Loads config/sensors/*.yaml.
SensorProfile LoadSensorProfile(const std::string& path);

/// Applies a SensorProfile to one set of encoders (link side or motor side),
/// sample by sample. Deterministic for a given seed.
class Encoder {
 public:
  Encoder(const SensorProfile& profile, int num_joints, double control_period, std::uint64_t seed);

  /// Measures the true angle [rad] and velocity [rad/s] at one sample.
  void Measure(const JointVector& angle, const JointVector& velocity, JointVector* measured_angle,
               JointVector* measured_velocity);

 private:
  double Quantize(double angle) const;

  SensorProfile profile_;
  double period_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  JointVector previous_angle_;
  bool has_previous_ = false;
};

}  // namespace cdi
