#include "cdi/model/arm.h"

#include <utility>

namespace cdi::model {

Arm::Arm(const ArmModel& planar_arm) : chain(ToSerialChain(planar_arm)), planar(planar_arm) {}

Arm::Arm(SerialChain spatial_chain) : chain(std::move(spatial_chain)) { ValidateSerialChain(chain); }

namespace {
// A planar arm made from `planar`, keeping the file(s) `like` came from.
Arm PlanarLike(const Arm& like, const ArmModel& planar) {
  Arm out(planar);
  out.chain.source = like.chain.source;
  out.chain.source_files = like.chain.source_files;
  return out;
}
}  // namespace

Arm WithMassScale(const Arm& arm, double mass_scale) {
  if (arm.planar) return PlanarLike(arm, WithMassScale(*arm.planar, mass_scale));
  Arm out = arm;
  for (ChainJoint& j : out.chain.joints) {
    for (BodyPart& b : j.bodies) {
      b.inertia.mass *= mass_scale;
      b.inertia.inertia_com *= mass_scale;
    }
  }
  return out;
}

Arm WithFrictionScale(const Arm& arm, double friction_scale) {
  if (arm.planar) return PlanarLike(arm, WithFrictionScale(*arm.planar, friction_scale));
  Arm out = arm;
  for (ChainJoint& j : out.chain.joints) {
    j.viscous_friction *= friction_scale;
    j.coulomb_friction *= friction_scale;
  }
  for (JointFlexibility& f : out.chain.flexibility) {
    f.motor_viscous_friction *= friction_scale;
    f.motor_coulomb_friction *= friction_scale;
  }
  return out;
}

JointVector EffortLimits(const Arm& arm) {
  JointVector limits(arm.num_joints());
  for (int i = 0; i < arm.num_joints(); ++i) {
    limits[i] = arm.chain.joints[static_cast<std::size_t>(i)].effort_limit;
  }
  return limits;
}

}  // namespace cdi::model
