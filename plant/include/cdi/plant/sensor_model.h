#pragma once
/// @file
/// What the encoders report: optional quantization, seeded white noise, and
/// velocity either true (plus noise) or by backward difference of the
/// measured angle over one control period.

#include <random>
#include <string>

#include "cdi/model/types.h"

namespace cdi::plant {

struct SensorProfile {
  std::string name = "ideal";
  int encoder_counts_per_rev = 0;   ///< 0 = no quantization
  double position_noise_std = 0.0;  ///< [rad]
  bool velocity_by_difference = false;
  double velocity_noise_std = 0.0;  ///< [rad/s] (true-velocity mode only)

  /// True if the profile measures exactly (no quantization, noise or differencing).
  bool ideal() const {
    return encoder_counts_per_rev == 0 && position_noise_std == 0.0 && !velocity_by_difference &&
           velocity_noise_std == 0.0;
  }
};

/// Loads config/sensors/*.yaml.
/// @param path the YAML file
/// @returns the profile
/// @throws ConfigError naming file, key, value and expectation on a bad, missing or unknown key
SensorProfile LoadSensorProfile(const std::string& path);

/// Applies a SensorProfile to one set of encoders (link side or motor side),
/// sample by sample. Deterministic for a given seed.
class Encoder {
 public:
  /// @param profile the sensor profile applied
  /// @param num_joints n, the number of encoders
  /// @param control_period the sample period [s], > 0 (velocity by difference)
  /// @param seed the random seed of the noise
  Encoder(const SensorProfile& profile, int num_joints, double control_period, std::uint64_t seed);

  /// Measures the true angle [rad] and velocity [rad/s] at one sample.
  /// @param angle true angles [rad], size n
  /// @param velocity true velocities [rad/s], size n
  /// @param measured_angle written: measured angles [rad], size n; not null
  /// @param measured_velocity written: measured velocities [rad/s], size n; not null
  void Measure(const model::JointVector& angle, const model::JointVector& velocity, model::JointVector* measured_angle,
               model::JointVector* measured_velocity);

 private:
  double Quantize(double angle) const;

  SensorProfile profile_;
  double period_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  model::JointVector previous_angle_;
  bool has_previous_ = false;
};

}  // namespace cdi::plant
