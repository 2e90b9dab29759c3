#include "cdi/plant/arm_plant.h"

#include <stdexcept>

#include "cdi/plant/simbody_arm.h"
#include "cdi/plant/simbody_chain.h"

namespace cdi::plant {

using model::Arm;
using model::ChainJoint;

std::unique_ptr<ArmPlant> MakeArmPlant(const Arm& arm, const Scenario& scenario, const PlantOptions& options) {
  if (arm.planar) return std::make_unique<SimbodyArmPlant>(*arm.planar, scenario, options);
  std::optional<ChainObstacle> wall;
  if (scenario.has_obstacle) {
    bool spheres = false;
    for (const ChainJoint& j : arm.chain.joints) spheres = spheres || !j.collision.empty();
    if (!spheres) {
      throw std::invalid_argument("scenario " + scenario.name + " has an obstacle, but arm " + arm.name() +
                                  " has no collision spheres to touch it (links.<name>.collision_spheres)");
    }
    ChainObstacle w;
    w.shape = scenario.obstacle.shape;
    w.wall_point = scenario.obstacle.wall_point;
    w.wall_normal = scenario.obstacle.wall_normal;
    w.ball_center = scenario.obstacle.ball_center;
    w.ball_radius = scenario.obstacle.ball_radius;
    w.stiffness = scenario.obstacle.stiffness;
    w.dissipation = scenario.obstacle.dissipation;
    w.appear_time = scenario.obstacle.appear_time;
    wall = w;
  }
  return std::make_unique<SimbodyChainPlant>(arm.chain, scenario.forces, wall, options);
}

}  // namespace cdi::plant
