#pragma once
// Helpers shared by tests: load the shipped arms and robots, draw random
// states, the links' inverse dynamics.
#include <algorithm>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "cdi/model/arm_dynamics.h"
#include "cdi/model/arm_model.h"
#include "cdi/model/types.h"

namespace cdi::test {

inline std::string SourcePath(const std::string& relative) { return std::string(CDI_SOURCE_DIR) + "/" + relative; }
inline model::ArmModel RigidArm() { return model::LoadArmModel(SourcePath("config/arms/rigid_2link.yaml")); }
inline model::ArmModel FlexibleArm() { return model::LoadArmModel(SourcePath("config/arms/flexible_2link.yaml")); }

/// The robot files shipped in config/robots (every .yaml), sorted.
inline std::vector<std::string> ShippedRobotFiles() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(SourcePath("config/robots"))) {
    if (e.path().extension() == ".yaml") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// Link-side inverse dynamics M q̈ + C q̇ + g + τ_f of `m` [N·m].
inline model::JointVector LinkTorque(const model::ArmModel& m, const model::JointVector& q,
                                     const model::JointVector& qd, const model::JointVector& qdd) {
  return model::MassMatrix(m, q) * qdd + model::CoriolisMatrix(m, q, qd) * qd + model::GravityTorque(m, q) +
         model::JointFrictionTorque(m, qd);
}

/// Uniform random joint vector in [-scale, scale]^n, from a fixed-seed engine.
inline model::JointVector RandomJoints(std::mt19937_64& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  model::JointVector v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

}  // namespace cdi::test
