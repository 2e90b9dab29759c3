/// cdi-faults — checks a fault plan and prints it as JSON.
///
/// The plan (faults/include/cdi/faults/fault_plan.h) is validated like every
/// cdi config: an error names the file, the key, the value and what was
/// expected, and the exit code is 1. The launcher (cdi-run --faults) reads
/// the JSON for the process faults it applies itself; the cdi processes read
/// the YAML for the network faults they suffer.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "app_main.h"
#include "cdi/faults/fault_plan.h"

int main(int argc, char** argv) {
  std::string plan;
  CLI::App app{"cdi-faults: validate a fault plan and print it as JSON"};
  app.footer(cdi::common::ExitCodeHelp());
  app.set_version_flag("--version", std::string("cdi-faults ") + CDI_VERSION);
  app.add_option("plan", plan, "fault plan YAML")->required()->check(CLI::ExistingFile);
  CDI_PARSE(app, argc, argv);
  return cdi::apps::RunMain("cdi-faults", [&] {
    std::printf("%s\n", cdi::faults::FaultPlanJson(cdi::faults::LoadFaultPlan(plan)).c_str());
    return 0;
  });
}
