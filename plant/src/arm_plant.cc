#include "cdi/plant/arm_plant.h"

#include <stdexcept>
#include <string>

#include "cdi/plant/simbody_chain.h"

namespace cdi::plant {

namespace {
struct IntegratorName {
  PlantIntegrator integrator;
  const char* name;
};
constexpr IntegratorName kIntegratorNames[] = {{PlantIntegrator::kRungeKuttaMerson, "rk-merson"},
                                               {PlantIntegrator::kRungeKutta3, "rk3"},
                                               {PlantIntegrator::kRungeKutta2, "rk2"},
                                               {PlantIntegrator::kSemiExplicitEuler2, "semi-explicit-euler2"}};
}  // namespace

PlantIntegrator ParsePlantIntegrator(const std::string& name) {
  std::string expected;
  for (const IntegratorName& n : kIntegratorNames) {
    if (name == n.name) return n.integrator;
    expected += std::string(expected.empty() ? "" : ", ") + n.name;
  }
  throw std::invalid_argument("plant integrator '" + name + "' is unknown; expected one of " + expected);
}

const char* PlantIntegratorName(PlantIntegrator integrator) {
  for (const IntegratorName& n : kIntegratorNames) {
    if (n.integrator == integrator) return n.name;
  }
  return "?";
}

std::unique_ptr<ArmPlant> MakeArmPlant(const model::Arm& arm, const Scenario& scenario, const PlantOptions& options) {
  return std::make_unique<SimbodyChainPlant>(arm, scenario, options);
}

}  // namespace cdi::plant
