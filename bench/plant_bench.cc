/// cdi-bench-plant — cost of the in-process Simbody plant per control step
/// and its real-time factor, for both shipped arms, closed loop with the
/// tracking controller on the paper's 2 rad/s motion (case A force at 6 s).
/// Also the plant's accuracy at each integrator setting: the largest joint-
/// angle difference to the CVODE reference (rtol 1e-10) over the same run.
/// Usage: build/bench/cdi-bench-plant [seconds=10]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "cdi/plant/simbody_arm.h"
#include "cdi/reaction/tracking_controller.h"
#include "cdi/sim/reference_comparison.h"

using namespace cdi;

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 10.0;
  std::printf("command: %s %.1f\n", argv[0], seconds);
  std::printf("%-16s %-17s %8s %11s %10s %17s %18s\n", "arm", "integrator", "accuracy", "us/step",
              "RT factor", "integ steps/step", "max|dq| vs CVODE");
  for (const char* name : {"rigid_2link", "flexible_2link"}) {
    const ArmModel arm = LoadArmModel(std::string(CDI_SOURCE_DIR) + "/config/arms/" + name + ".yaml");
    const Scenario sc = LoadScenario(std::string(CDI_SOURCE_DIR) + "/config/scenarios/paper_case_a.yaml", arm);
    const TrackingGains gains =
        LoadTrackingGains(std::string(CDI_SOURCE_DIR) + "/config/controllers/tracking.yaml", arm.num_joints());
    TrackingController controller(arm, sc.trajectory, gains);
    ReferenceSetup ref_setup;
    ref_setup.arm = arm;
    ref_setup.scenario = sc;
    ref_setup.tracking = gains;
    ref_setup.duration = seconds;
    const ReferenceResult ref = RunReference(ref_setup);
    struct Setting { PlantIntegrator integrator; const char* name; double accuracy; };
    for (const Setting& st : {Setting{PlantIntegrator::kRungeKuttaMerson, "rk-merson", 1e-6},
                              Setting{PlantIntegrator::kRungeKuttaMerson, "rk-merson", 1e-9},
                              Setting{PlantIntegrator::kRungeKutta3, "rk3", 1e-6},
                              Setting{PlantIntegrator::kRungeKutta3, "rk3", 1e-8},
                              Setting{PlantIntegrator::kSemiExplicitEuler2, "semi-expl-euler2", 1e-6},
                              Setting{PlantIntegrator::kSemiExplicitEuler2, "semi-expl-euler2", 1e-8}}) {
      const double accuracy = st.accuracy;
      SimbodyArmPlant plant(arm, sc.forces, PlantOptions{1e-3, accuracy, st.integrator});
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
      const double dq = MaxAngleDifference(RunClosedLoop(cl), ref);
      std::printf("%-16s %-17s %8.0e %11.2f %10.1f %17.2f %18.2e\n", name, st.name, accuracy,
                  wall / static_cast<double>(steps) * 1e6, seconds / wall,
                  static_cast<double>(plant.integrator_steps()) / static_cast<double>(steps), dq);
    }
  }
  return 0;
}
