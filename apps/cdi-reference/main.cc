/// cdi-reference — the SUNDIALS CVODE reference for one arm and scenario: a
/// planar arm (config/arms/) or a robot (config/robots/), on the Pinocchio
/// model of its chain, independent of the Simbody plant.
/// Prints, and writes as JSON (--json), the figures that validate cdi:
///  1. continuous observers, continuous controller: |r − τ_e| / |τ_e| at the
///     end of the run (observer models exact);
///  2. the Simbody plant against CVODE with the torque held per period:
///     the largest joint-angle difference [rad];
///  3. the discrete observers (shipped models, +3 % mass) against the
///     continuous ones on the reference's samples, with their bound [N·m].
/// Usage: cdi-reference --arm A --scenario S [--observer O ...] [--json out.json]
/// The JSON is written the one way outputs are (cdi/common/atomic_file.h): an
/// existing file is replaced whole and the tool says so; an error leaves it
/// untouched (exit 1); it may be none of the input files.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <sstream>

#include "app_main.h"
#include "cdi/common/atomic_file.h"
#include "cdi/common/interrupt.h"
#include "cdi/sim/reference_comparison.h"
#include "inputs.h"

int main(int argc, char** argv) {
  using namespace cdi::apps;
  using namespace cdi::common;
  using namespace cdi::model;
  using namespace cdi::observer;
  using namespace cdi::plant;
  using namespace cdi::reaction;
  using namespace cdi::reference;
  using namespace cdi::sim;
  std::string arm_path = "config/arms/rigid_2link.yaml", scenario = "config/scenarios/paper_case_a.yaml";
  std::string controller = "config/controllers/tracking.yaml", json;
  std::vector<std::string> observers{"config/observers/first_order.yaml", "config/observers/second_order.yaml"};
  double rtol = 1e-10, atol = 1e-12;
  CLI::App app{"cdi-reference: CVODE closed-loop reference of an arm (planar or robot) and the figures it validates"};
  app.footer(cdi::common::ExitCodeHelp());
  app.set_version_flag("--version", std::string("cdi-reference ") + CDI_VERSION);
  app.add_option("--arm", arm_path, "arm YAML: a planar arm (config/arms/) or a robot (config/robots/)")
      ->check(CLI::ExistingFile);
  app.add_option("--scenario", scenario, "scenario YAML")->check(CLI::ExistingFile);
  app.add_option("--controller", controller, "controller YAML")->check(CLI::ExistingFile);
  app.add_option("--observer", observers, "observer YAML (repeatable)")->check(CLI::ExistingFile);
  app.add_option("--rtol", rtol, "CVODE relative tolerance")->check(Within(1e-14, 1e-3, ""));
  app.add_option("--atol", atol, "CVODE absolute tolerance")->check(Within(1e-16, 1e-3, ""));
  app.add_option("--json", json, "write the figures here");
  CDI_PARSE(app, argc, argv);
  cdi::common::InstallInterruptHandler("cdi-reference");
  try {
    ReferenceSetup s;
    s.arm = LoadArm(arm_path);
    if (!json.empty()) {
      // Refused before the run: an input as the output, or an output that cannot be written.
      std::vector<std::string> inputs{arm_path, scenario, controller};
      inputs.insert(inputs.end(), observers.begin(), observers.end());
      RefuseSameFiles(json, inputs);
      AtomicFile probe(json);
    }
    s.scenario = LoadScenario(scenario, s.arm);
    s.tracking = LoadTrackingGains(controller, s.arm);
    for (const auto& o : observers) s.observers.push_back(LoadObserverConfig(o, s.arm.num_joints()));
    s.rtol = rtol;
    s.atol = atol;
    std::printf("command: %s --arm %s --scenario %s (CVODE BDF, rtol %.0e, atol %.0e)\n", argv[0], arm_path.c_str(),
                scenario.c_str(), rtol, atol);

    // 1. Continuous everything, exact observer models.
    ReferenceSetup exact = s;
    exact.hold_torque = false;
    for (auto& o : exact.observers) o.model_mass_scale = 1.0;
    const auto t0 = std::chrono::steady_clock::now();
    const ReferenceResult cont = RunReference(exact);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const ReferenceSample& last = cont.samples.back();
    const double scale = std::max(last.tau_ext.cwiseAbs().maxCoeff(), 1e-300);
    std::printf("1. continuous observers at t = %.3f s (|tau_e| = %.4g N·m; %ld CVODE steps, %.2f s wall):\n", last.t,
                scale, cont.cvode_steps, wall);
    std::vector<double> rel;
    for (std::size_t o = 0; o < s.observers.size(); ++o) {
      rel.push_back((last.r[o] - last.tau_ext).cwiseAbs().maxCoeff() / scale);
      std::printf("   %-24s |r - tau_e| / |tau_e| = %.2e\n", s.observers[o].name.c_str(), rel.back());
    }
    // 2. Plant vs reference, held torque.
    ReferenceSetup held = s;
    held.observers.clear();
    ClosedLoopSetup p;
    p.arm = s.arm;
    p.scenario = s.scenario;
    p.tracking = s.tracking;
    const double dq = MaxAngleDifference(RunClosedLoop(p), RunReference(held));
    std::printf("2. Simbody plant (RK-Merson, accuracy %.0e) vs CVODE, torque held per %.0f ms: max |dq| = %.2e rad\n",
                p.plant.accuracy, s.control_period * 1e3, dq);
    // 3. Discrete vs continuous observers.
    const std::vector<DiscretizationCheck> checks = CompareDiscreteObservers(s, RunReference(s));
    std::printf("3. discrete vs continuous observers (shipped models):\n");
    for (std::size_t o = 0; o < checks.size(); ++o) {
      std::printf("   %-24s max |dr| = %.2e N·m (bound %.2e)\n", s.observers[o].name.c_str(), checks[o].max_difference,
                  checks[o].bound);
    }
    if (!json.empty()) {
      std::ostringstream f;
      f << "{\n  \"arm\": \"" << s.arm.name() << "\",\n  \"scenario\": \"" << s.scenario.name
        << "\",\n  \"rtol\": " << rtol << ",\n  \"plant_max_angle_difference_rad\": " << dq
        << ",\n  \"observers\": [\n";
      for (std::size_t o = 0; o < checks.size(); ++o) {
        f << "    {\"name\": \"" << s.observers[o].name << "\", \"steady_state_relative_error\": " << rel[o]
          << ", \"discrete_max_difference_Nm\": " << checks[o].max_difference
          << ", \"discrete_bound_Nm\": " << checks[o].bound << "}" << (o + 1 < checks.size() ? "," : "") << "\n";
      }
      f << "  ]\n}\n";
      WriteFileAtomically(json, f.str(), "cdi-reference");
      std::printf("wrote %s\n", json.c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cdi-reference: %s\n", e.what());
    return 1;
  }
}
