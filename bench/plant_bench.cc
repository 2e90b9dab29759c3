/// cdi-bench-plant — cost of the in-process Simbody plant per control step
/// and its real-time factor, for both shipped arms, closed loop with the
/// tracking controller on the paper's 2 rad/s motion (case A force at 6 s).
/// Also the plant's accuracy at each integrator setting: the largest joint-
/// angle difference to the CVODE reference (rtol 1e-10) over the same run,
/// and what it does to detection: the largest difference of the second-order
/// observer's residual r from its value on the default plant (RK-Merson 1e-9)
/// in free motion (to set beside the threshold band, ±0.02 N·m noise-free)
/// and after the 2 N force's onset at 6 s (beside the ≈ 1 N·m it causes).
/// Usage: build/bench/cdi-bench-plant [seconds=10]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "cdi/observer/observer_config.h"
#include "cdi/plant/simbody_chain.h"
#include "cdi/reaction/tracking_controller.h"
#include "cdi/sim/reference_comparison.h"

using namespace cdi::model;
using namespace cdi::observer;
using namespace cdi::plant;
using namespace cdi::reaction;
using namespace cdi::reference;
using namespace cdi::sim;

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 10.0;
  std::printf("command: %s %.1f\n", argv[0], seconds);
  std::printf("%-16s %-17s %8s %9s %9s %7s %6s %7s %16s %12s %12s\n", "arm", "integrator", "accuracy", "us/step", "RT",
              "steps", "evals", "us/eval", "max|dq| vs CVODE", "dr free", "dr force");
  std::printf(
      "(RT: real-time factor; steps, evals: integrator steps and forward-dynamics evaluations per 1 ms\n"
      " control step; us/eval: cost per evaluation including the integrator's overhead; dq [rad]\n"
      " against CVODE rtol 1e-10; dr [N m]: largest difference of the second-order observer's residual\n"
      " from its value on the default plant, before the force (free motion: what the band sees) and\n"
      " from its onset (the response to the 2 N step))\n");
  for (const char* name : {"rigid_2link", "flexible_2link"}) {
    const ArmModel arm = LoadArmModel(std::string(CDI_SOURCE_DIR) + "/config/arms/" + name + ".yaml");
    const Scenario sc = LoadScenario(std::string(CDI_SOURCE_DIR) + "/config/scenarios/paper_case_a.yaml", arm);
    const TrackingGains gains =
        LoadTrackingGains(std::string(CDI_SOURCE_DIR) + "/config/controllers/tracking.yaml", arm);
    TrackingController controller(arm, sc.trajectory, gains);
    const ObserverConfig observer =
        LoadObserverConfig(std::string(CDI_SOURCE_DIR) + "/config/observers/second_order.yaml", arm.num_joints());
    ReferenceSetup ref_setup;
    ref_setup.arm = arm;
    ref_setup.scenario = sc;
    ref_setup.tracking = gains;
    ref_setup.duration = seconds;
    const ReferenceResult ref = RunReference(ref_setup);
    struct Setting {
      PlantIntegrator integrator;
      const char* name;
      double accuracy;
    };
    // The default first: the others' residuals are compared with its.
    const Setting settings[] = {{PlantIntegrator::kRungeKuttaMerson, "rk-merson", 1e-9},
                                {PlantIntegrator::kRungeKuttaMerson, "rk-merson", 1e-6},
                                {PlantIntegrator::kRungeKutta3, "rk3", 1e-6},
                                {PlantIntegrator::kRungeKutta3, "rk3", 1e-8},
                                {PlantIntegrator::kRungeKutta2, "rk2", 1e-4},
                                {PlantIntegrator::kRungeKutta2, "rk2", 1e-6},
                                {PlantIntegrator::kSemiExplicitEuler2, "semi-expl-euler2", 1e-6}};
    std::vector<JointVector> default_r;
    double onset = seconds;
    for (const ForceSpec& f : sc.forces) onset = std::min(onset, f.onset);
    for (const Setting& st : settings) {
      const double accuracy = st.accuracy;
      SimbodyChainPlant plant(Arm(arm), sc, PlantOptions{1e-3, accuracy, st.integrator});
      JointVector q, qd, qdd;
      sc.trajectory.Evaluate(0.0, &q, &qd, &qdd);
      plant.ResetOnTrajectory(q, qd);
      const long steps = static_cast<long>(seconds * 1000.0);
      const auto t0 = std::chrono::steady_clock::now();
      for (long k = 0; k < steps; ++k) {
        const PlantState& s = plant.state();
        MeasuredState x{k, s.time, s.q, s.qd, s.theta, s.thetad, plant.applied_torque(), {}};
        plant.Step(controller.Compute(x));
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ClosedLoopSetup cl;
      cl.arm = arm;
      cl.scenario = sc;
      cl.tracking = gains;
      cl.plant.accuracy = accuracy;
      cl.plant.integrator = st.integrator;
      cl.duration = seconds;
      cl.observers = {observer};
      const ClosedLoopTrace trace = RunClosedLoop(cl);
      const double dq = MaxAngleDifference(trace, ref);
      const std::vector<JointVector>& r = trace.observers[0].r;
      if (default_r.empty()) default_r = r;
      double dr_free = 0.0, dr_force = 0.0;  // before / from the force onset
      for (std::size_t k = 0; k < r.size() && k < default_r.size(); ++k) {
        double& dr = trace.t[k] < onset ? dr_free : dr_force;
        dr = std::max(dr, (r[k] - default_r[k]).cwiseAbs().maxCoeff());
      }
      const double us_per_step = wall / static_cast<double>(steps) * 1e6;
      const double evals = static_cast<double>(plant.dynamics_evaluations()) / static_cast<double>(steps);
      std::printf("%-16s %-17s %8.0e %9.2f %9.1f %7.2f %6.1f %7.2f %16.2e %12.2e %12.2e\n", name, st.name, accuracy,
                  us_per_step, seconds / wall,
                  static_cast<double>(plant.integrator_steps()) / static_cast<double>(steps), evals,
                  us_per_step / evals, dq, dr_free, dr_force);
    }
  }
  return 0;
}
