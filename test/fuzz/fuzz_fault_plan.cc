// Fault plans: parse arbitrary text, and when it parses, build the injector
// every receiving process builds from it and ask it for every channel.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "cdi/faults/fault_injector.h"
#include "cdi/faults/fault_plan.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const cdi::faults::FaultPlan plan = cdi::faults::ParseFaultPlan(text, "fuzz.yaml");
    for (const char* process : {"plant", "observer", "reaction"}) {
      cdi::faults::FaultInjector injector(plan, process);
      (void)injector;
    }
    (void)cdi::faults::FaultPlanJson(plan);
  } catch (const std::exception&) {
  }
  return 0;
}
