// Every YAML config reader on arbitrary text: arm, observer, sensor,
// scenario, threshold, fault plan (the first byte picks the reader). Any
// ConfigError (or other std::exception) is the expected refusal; a crash,
// leak or sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "cdi/faults/fault_plan.h"
#include "cdi/model/arm_model.h"
#include "cdi/observer/observer_config.h"
#include "cdi/observer/threshold.h"
#include "cdi/plant/scenario.h"
#include "cdi/plant/sensor_model.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static cdi::fuzz::MemFile file("cdi-fuzz-yaml");
  static const cdi::ArmModel arm = cdi::LoadArmModel(std::string(CDI_SOURCE_DIR) + "/config/arms/rigid_2link.yaml");
  const std::string& path = file.Set(data + 1, size - 1);
  try {
    switch (data[0] % 6) {
      case 0:
        cdi::LoadArmModel(path);
        break;
      case 1:
        cdi::LoadObserverConfig(path, 2);
        break;
      case 2:
        cdi::LoadSensorProfile(path);
        break;
      case 3:
        cdi::LoadScenario(path, arm);
        break;
      case 4:
        cdi::LoadThreshold(path, 2);
        break;
      default:
        cdi::LoadFaultPlan(path);
        break;
    }
  } catch (const std::exception&) {
  }
  return 0;
}
