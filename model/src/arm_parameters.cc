#include "cdi/model/arm_parameters.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cdi::model {

Eigen::VectorXd DynamicParameters(const ArmModel& model) {
  Eigen::VectorXd p(kParametersPerLink * model.num_joints());
  for (int i = 0; i < model.num_joints(); ++i) {
    const LinkParameters& l = model.links[static_cast<std::size_t>(i)];
    p.segment<kParametersPerLink>(kParametersPerLink * i) << l.mass, l.mass * l.com.x(), l.mass * l.com.y(),
        l.inertia_com + l.mass * l.com.squaredNorm(), l.viscous_friction, l.coulomb_friction;
  }
  return p;
}

ArmModel WithDynamicParameters(const ArmModel& model, const Eigen::VectorXd& p) {
  if (p.size() != kParametersPerLink * model.num_joints()) {
    throw std::invalid_argument("WithDynamicParameters: expected " +
                                std::to_string(kParametersPerLink * model.num_joints()) + " parameters, got " +
                                std::to_string(p.size()));
  }
  ArmModel out = model;
  for (int i = 0; i < model.num_joints(); ++i) {
    const Eigen::Index b = kParametersPerLink * i;
    const double m = p[b];
    if (!(m > 0.0)) {
      throw std::invalid_argument("WithDynamicParameters: link " + std::to_string(i + 1) + " mass " +
                                  std::to_string(m) + " kg, expected > 0");
    }
    LinkParameters& l = out.links[static_cast<std::size_t>(i)];
    l.mass = m;
    l.com = Eigen::Vector2d(p[b + 1] / m, p[b + 2] / m);
    l.inertia_com = p[b + 3] - m * l.com.squaredNorm();
    l.viscous_friction = p[b + 4];
    l.coulomb_friction = p[b + 5];
  }
  return out;
}

Eigen::VectorXd DynamicParameterScales(const ArmModel& model) {
  Eigen::VectorXd s = DynamicParameters(model).cwiseAbs();
  for (int i = 0; i < model.num_joints(); ++i) {
    const LinkParameters& l = model.links[static_cast<std::size_t>(i)];
    const Eigen::Index b = kParametersPerLink * i;
    const double m = std::max(l.mass, 1e-3), len = std::max(l.length, 1e-3);
    const double floors[kParametersPerLink] = {m, m * len, m * len, m * len * len, 0.01, 0.01};
    for (int k = 0; k < kParametersPerLink; ++k) s[b + k] = std::max(s[b + k], 0.1 * floors[k]);
  }
  return s;
}

}  // namespace cdi::model
