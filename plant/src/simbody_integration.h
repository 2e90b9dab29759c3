#pragma once
// Internal to cdi::plant: the integrator every Simbody plant uses, and the
// step to an exact time. Not installed.
#include <Simbody.h>

#include <memory>
#include <stdexcept>

#include "cdi/plant/arm_plant.h"

namespace cdi::plant::internal {

/// The integrator `options` names, at its accuracy, stepping to exact times
/// (no interpolation, no internal steps returned).
inline std::unique_ptr<SimTK::Integrator> MakeIntegrator(const SimTK::MultibodySystem& system,
                                                         const PlantOptions& options) {
  std::unique_ptr<SimTK::Integrator> integrator;
  switch (options.integrator) {
    case PlantIntegrator::kRungeKuttaMerson:
      integrator = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(system);
      break;
    case PlantIntegrator::kRungeKutta3:
      integrator = std::make_unique<SimTK::RungeKutta3Integrator>(system);
      break;
    case PlantIntegrator::kRungeKutta2:
      integrator = std::make_unique<SimTK::RungeKutta2Integrator>(system);
      break;
    case PlantIntegrator::kSemiExplicitEuler2:
      integrator = std::make_unique<SimTK::SemiExplicitEuler2Integrator>(system);
      break;
  }
  integrator->setAccuracy(options.accuracy);
  integrator->setAllowInterpolation(false);
  integrator->setReturnEveryInternalStep(false);
  return integrator;
}

/// Integrates to exactly t. After a reinitialize() the first stepTo() only
/// reports StartOfContinuousInterval, so it keeps stepping until t is
/// reached; t is also the scheduled event time, so no step crosses it.
/// @throws std::runtime_error if the integrator makes no progress.
inline void AdvanceTo(SimTK::Integrator& integrator, double t) {
  for (int guard = 0; integrator.getTime() < t; ++guard) {
    if (guard > 1000000) throw std::runtime_error("Simbody plant: integrator stalled");
    integrator.stepTo(t, t);
  }
}

}  // namespace cdi::plant::internal
