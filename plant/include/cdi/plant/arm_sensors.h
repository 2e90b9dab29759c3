#pragma once
/// @file
/// The arm's encoders as the controller and observer see them: link-side
/// and (flexible arm) motor-side Encoders, and the elastic torque from them.
/// Used by cdi-plant and by in-process runs, so both measure identically.

#include <cstdint>

#include "cdi/model/arm.h"
#include "cdi/model/measured_state.h"
#include "cdi/plant/arm_plant.h"
#include "cdi/plant/sensor_model.h"

namespace cdi::plant {

class ArmSensors {
 public:
  /// Link encoders use `seed`, motor encoders `seed + 7919`.
  /// @param profile the sensor profile (quantization, noise, velocity estimate)
  /// @param arm the arm measured (its joint count; motor encoders if flexible)
  /// @param control_period the sample period [s], > 0
  /// @param seed the random seed of the noise
  ArmSensors(const SensorProfile& profile, const model::Arm& arm, double control_period, std::uint64_t seed);
  /// Measures the plant's current state (step, time, angles, velocities,
  /// applied torque, K(θ − q) from the measured encoders).
  /// @param plant the plant measured
  /// @param x written: the measured sample; not null
  void Measure(const ArmPlant& plant, model::MeasuredState* x);

 private:
  Encoder link_, motor_;
  bool flexible_ = false;
  model::JointVector stiffness_;  // K per joint (flexible)
};

}  // namespace cdi::plant
