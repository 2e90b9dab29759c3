#include "cdi/model/arm_model.h"

#include "cdi/common/config.h"

namespace cdi::model {

using common::ConfigNode;

ArmModel LoadArmModel(const std::string& path) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  ArmModel model;
  model.name = root.GetString("name");
  const Eigen::VectorXd gravity = root.GetVector("gravity", 2, -100.0, 100.0);
  model.gravity = gravity.head<2>();
  model.coulomb_smoothing_velocity = root.GetDouble("coulomb_smoothing_velocity", 1e-6, 10.0);
  const std::string kind = root.GetString("kind", {"rigid", "flexible"});
  model.flexible = kind == "flexible";
  const std::vector<ConfigNode> links = root.GetChildList("links", 1);
  if (static_cast<int>(links.size()) > kMaxJoints) {
    root.Fail("links", std::to_string(links.size()) + " links", "at most " + std::to_string(kMaxJoints) + " links");
  }
  for (const ConfigNode& l : links) {
    LinkParameters p;
    p.length = l.GetDouble("length", 1e-3, 10.0);
    p.mass = l.GetDouble("mass", 1e-6, 1e3);
    p.com = l.GetVector("com", 2, -10.0, 10.0).head<2>();
    p.inertia_com = l.GetDouble("inertia_com", 0.0, 1e3);
    p.viscous_friction = l.GetDouble("viscous_friction", 0.0, 1e3);
    p.coulomb_friction = l.GetDouble("coulomb_friction", 0.0, 1e3);
    if (model.flexible) {
      const ConfigNode f = l.GetChild("joint");
      JointFlexibility j;
      j.rotor_inertia = f.GetDouble("rotor_inertia", 1e-9, 1e3);
      j.stiffness = f.GetDouble("stiffness", 1e-3, 1e9);
      j.damping = f.GetDouble("damping", 0.0, 1e6);
      j.motor_viscous_friction = f.GetDouble("motor_viscous_friction", 0.0, 1e3);
      j.motor_coulomb_friction = f.GetDouble("motor_coulomb_friction", 0.0, 1e3);
      f.Finish();
      model.flexibility.push_back(j);
    }
    l.Finish();
    model.links.push_back(p);
  }
  root.Finish();
  return model;
}

ArmModel WithMassScale(const ArmModel& model, double mass_scale) {
  ArmModel out = model;
  for (LinkParameters& l : out.links) {
    l.mass *= mass_scale;
    l.inertia_com *= mass_scale;
  }
  return out;
}

ArmModel WithFrictionScale(const ArmModel& model, double friction_scale) {
  ArmModel out = model;
  for (LinkParameters& l : out.links) {
    l.viscous_friction *= friction_scale;
    l.coulomb_friction *= friction_scale;
  }
  for (JointFlexibility& f : out.flexibility) {
    f.motor_viscous_friction *= friction_scale;
    f.motor_coulomb_friction *= friction_scale;
  }
  return out;
}

}  // namespace cdi::model
