#pragma once
// Helpers shared by tests: load the shipped arms, draw random states.
#include <random>
#include <string>

#include "cdi/model/arm_model.h"
#include "cdi/model/types.h"

namespace cdi::test {

inline std::string SourcePath(const std::string& relative) { return std::string(CDI_SOURCE_DIR) + "/" + relative; }
inline model::ArmModel RigidArm() { return model::LoadArmModel(SourcePath("config/arms/rigid_2link.yaml")); }
inline model::ArmModel FlexibleArm() { return model::LoadArmModel(SourcePath("config/arms/flexible_2link.yaml")); }

/// Uniform random joint vector in [-scale, scale]^n, from a fixed-seed engine.
inline model::JointVector RandomJoints(std::mt19937_64& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  model::JointVector v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

}  // namespace cdi::test
