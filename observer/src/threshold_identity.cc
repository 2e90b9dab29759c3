#include "cdi/observer/threshold_identity.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <sstream>

#include "cdi/common/config.h"

namespace cdi::observer {

using common::ConfigError;
using model::Arm;
using model::ArmModel;
using model::BodyPart;
using model::ChainJoint;
using model::JointFlexibility;
using model::LinkParameters;
using model::SerialChain;

std::string ParameterHash(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const char c : text) {
    h ^= static_cast<std::uint8_t>(c);
    h *= 1099511628211ULL;
  }
  char b[17];
  std::snprintf(b, sizeof(b), "%016llx", static_cast<unsigned long long>(h));
  return b;
}

namespace {
void Write(std::ostringstream& o, const Eigen::Isometry3d& x) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) o << " " << x.matrix()(r, c);
  }
}
void Write(std::ostringstream& o, const Eigen::Vector3d& v) { o << " " << v.x() << " " << v.y() << " " << v.z(); }
}  // namespace

std::string ArmParameterText(const Arm& any) {
  std::ostringstream o;
  o.precision(17);
  if (!any.planar) {
    const SerialChain& c = any.chain;
    o << "name " << c.name << "\nflexible " << c.flexible << "\ngravity";
    Write(o, c.gravity);
    o << "\ncoulomb_smoothing_velocity " << c.coulomb_smoothing_velocity << "\nbase";
    Write(o, c.base);
    o << "\ntool";
    Write(o, c.tool);
    o << "\n";
    for (const ChainJoint& j : c.joints) {
      o << "joint " << j.name << " " << static_cast<int>(j.kind);
      Write(o, j.origin);
      Write(o, j.axis);
      o << " " << j.lower << " " << j.upper << " " << j.velocity_limit << " " << j.effort_limit << " "
        << j.viscous_friction << " " << j.coulomb_friction << "\n";
      for (const BodyPart& b : j.bodies) {
        o << "body " << b.name;
        Write(o, b.pose);
        o << " " << b.inertia.mass;
        Write(o, b.inertia.com);
        for (int r = 0; r < 3; ++r) {
          for (int k = r; k < 3; ++k) o << " " << b.inertia.inertia_com(r, k);
        }
        o << "\n";
      }
    }
    for (const JointFlexibility& f : c.flexibility) {
      o << "flexibility " << f.rotor_inertia << " " << f.stiffness << " " << f.damping << " "
        << f.motor_viscous_friction << " " << f.motor_coulomb_friction << "\n";
    }
    return o.str();
  }
  const ArmModel& arm = *any.planar;
  o << "name " << arm.name << "\nflexible " << arm.flexible << "\ngravity " << arm.gravity.x() << " " << arm.gravity.y()
    << "\ncoulomb_smoothing_velocity " << arm.coulomb_smoothing_velocity << "\n";
  for (const LinkParameters& l : arm.links) {
    o << "link " << l.length << " " << l.mass << " " << l.com.x() << " " << l.com.y() << " " << l.inertia_com << " "
      << l.viscous_friction << " " << l.coulomb_friction << "\n";
  }
  for (const JointFlexibility& f : arm.flexibility) {
    o << "joint " << f.rotor_inertia << " " << f.stiffness << " " << f.damping << " " << f.motor_viscous_friction << " "
      << f.motor_coulomb_friction << "\n";
  }
  return o.str();
}

std::string ObserverKindName(ObserverKind kind) {
  switch (kind) {
    case ObserverKind::kFirstOrder:
      return "first_order";
    case ObserverKind::kSecondOrder:
      return "second_order";
    case ObserverKind::kMomentumGlr:
      return "momentum_glr";
    case ObserverKind::kSlidingMode:
      return "sliding_mode";
    case ObserverKind::kKalman:
      return "kalman";
  }
  return "unknown";
}

ThresholdIdentity MakeThresholdIdentity(const ObserverConfig& detector, const Arm& arm, const std::string& sensor_name,
                                        const std::string& sensor_text, double sample_period) {
  ThresholdIdentity id;
  id.detector_kind = ObserverKindName(detector.gains.kind);
  id.detector_name = detector.name;
  id.detector_hash = ParameterHash(ObserverConfigText(detector));
  id.arm_name = arm.name();
  id.arm_kind = arm.flexible() ? "flexible" : "rigid";
  id.arm_joints = arm.num_joints();
  id.arm_hash = ParameterHash(ArmParameterText(arm));
  id.sensor_name = sensor_name;
  id.sensor_hash = ParameterHash(sensor_text);
  id.sample_period = sample_period;
  return id;
}

void CheckThresholdPeriod(const Threshold& th, const std::string& path, double period, const std::string& source) {
  const double have = th.identity.sample_period;
  if (have == 0.0 || std::abs(have / period - 1.0) <= kThresholdPeriodTolerance) return;
  std::ostringstream m;
  m.precision(9);
  m << path << ": key 'identity.sample_period': value '" << have << "' s (" << 1.0 / have << " Hz): expected " << period
    << " s (" << 1.0 / period << " Hz, " << source
    << "): this threshold was calibrated at another sample rate; calibrate one at it with cdi-calibrate";
  throw ConfigError(m.str());
}

void CheckThresholdIdentity(const Threshold& th, const std::string& path, const ObserverConfig& detector,
                            const Arm& arm) {
  const ThresholdIdentity want = MakeThresholdIdentity(detector, arm, "", "", 0.0);
  const ThresholdIdentity& have = th.identity;
  auto check = [&](const std::string& key, const std::string& found, const std::string& expected,
                   const std::string& what) {
    if (found == expected) return;
    throw ConfigError(path + ": key 'identity." + key + "': value '" + found + "': expected '" + expected + "' (" +
                      what + "): this threshold was calibrated for another " +
                      (key.rfind("arm", 0) == 0 ? "arm" : "detector") + "; calibrate one for it with cdi-calibrate");
  };
  check("detector.kind", have.detector_kind, want.detector_kind, "the kind of observer '" + detector.name + "'");
  check("detector.name", have.detector_name, want.detector_name, "the observer config's name");
  check("detector.hash", have.detector_hash, want.detector_hash,
        "the hash of observer '" + detector.name + "''s parameters");
  check("arm.name", have.arm_name, want.arm_name, "the --arm");
  check("arm.kind", have.arm_kind, want.arm_kind, "the kind of arm '" + arm.name() + "'");
  check("arm.joints", std::to_string(have.arm_joints), std::to_string(want.arm_joints),
        "the joints of arm '" + arm.name() + "'");
  check("arm.hash", have.arm_hash, want.arm_hash, "the hash of arm '" + arm.name() + "''s parameters");
}

}  // namespace cdi::observer
