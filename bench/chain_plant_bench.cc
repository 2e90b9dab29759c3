/// cdi-bench-chain-plant — cost of the Simbody plant of every shipped robot
/// (config/robots/*.yaml, rigid and flexible) per 1 ms control step and its
/// real-time factor, beside the planar arms in the same run, and the cost of
/// the detectors' Pinocchio model per sample
/// (M, Cᵀq̇ and g at one state: what a momentum observer evaluates).
/// Closed loop: computed torque on the Pinocchio model (rigid) or motor PD
/// with gravity compensation (flexible) along a sinusoid about the middle
/// of the joint ranges (0.3 rad, 0.2–0.5 Hz).
/// Then the throughput of one sweep run: the in-process closed loop
/// (RunClosedLoop) with the six detectors watching, realistic encoders, the
/// sweeps' plant setting (rk2 1e-4), on the planar arms and the Panda, in
/// simulated seconds per wall second.
/// Usage: build/bench/cdi-bench-chain-plant [seconds=5] [robot.yaml ...]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "cdi/model/chain_dynamics.h"
#include "cdi/model/robot.h"
#include "cdi/plant/simbody_chain.h"
#include "cdi/sim/calibration.h"
#include "cdi/sim/closed_loop.h"

using namespace cdi::model;
using namespace cdi::observer;
using namespace cdi::plant;
using namespace cdi::reaction;
using namespace cdi::sim;

namespace {

struct Motion {
  JointVector centre, amplitude, omega;
  void At(double t, JointVector* q, JointVector* qd, JointVector* qdd) const {
    *q = centre;
    *qd = *qdd = JointVector::Zero(centre.size());
    for (int i = 0; i < centre.size(); ++i) {
      (*q)[i] += amplitude[i] * std::sin(omega[i] * t);
      (*qd)[i] = amplitude[i] * omega[i] * std::cos(omega[i] * t);
      (*qdd)[i] = -amplitude[i] * omega[i] * omega[i] * std::sin(omega[i] * t);
    }
  }
};

Motion MotionFor(const SerialChain& chain) {
  const int n = chain.num_joints();
  Motion m{JointVector::Zero(n), JointVector::Zero(n), JointVector::Zero(n)};
  for (int i = 0; i < n; ++i) {
    const ChainJoint& j = chain.joints[static_cast<std::size_t>(i)];
    const bool limited = j.lower > -1e299 && j.upper < 1e299;
    m.centre[i] = limited ? 0.5 * (j.lower + j.upper) : 0.0;
    const double half_range = limited ? 0.5 * (j.upper - j.lower) : 1.0;
    m.amplitude[i] = std::min(0.3, 0.5 * half_range) * (j.kind == JointKind::kPrismatic ? 0.1 : 1.0);
    m.omega[i] = 2.0 * M_PI * (0.2 + 0.3 * static_cast<double>(i) / std::max(1, n - 1));
  }
  return m;
}

// Torque for the state; rigid: computed torque, flexible: motor PD about
// θ_d = q_d + K⁻¹ g(q_d) with g(q_d) fed forward.
JointVector Control(const ChainModel& model, ChainData& data, const Motion& motion, double t, const PlantState& s) {
  const SerialChain& chain = model.chain();
  JointVector qd_ref, q_ref, qdd_ref;
  motion.At(t, &q_ref, &qd_ref, &qdd_ref);
  const int n = chain.num_joints();
  if (!chain.flexible) {
    const JointVector a = qdd_ref + 400.0 * (q_ref - s.q) + 40.0 * (qd_ref - s.qd);
    return InverseDynamics(model, data, s.q, s.qd, a) + JointFrictionTorque(chain, s.qd);
  }
  const JointVector g = GravityTorque(model, data, q_ref);
  JointVector tau(n);
  for (int i = 0; i < n; ++i) {
    const JointFlexibility& f = chain.flexibility[static_cast<std::size_t>(i)];
    const double theta_ref = q_ref[i] + g[i] / f.stiffness;
    const double kp = 0.5 * f.stiffness, kd = 2.0 * std::sqrt(kp * f.rotor_inertia);
    tau[i] = g[i] + kp * (theta_ref - s.theta[i]) + kd * (qd_ref[i] - s.thetad[i]);
  }
  return tau;
}

struct Row {
  double us_per_step, real_time, evals;
};

template <typename Plant>
Row RunLoop(Plant& plant, const ChainModel& model, const Motion& motion, double seconds) {
  ChainData data(model);
  JointVector q, qd, qdd;
  motion.At(0.0, &q, &qd, &qdd);
  plant.ResetOnTrajectory(q, qd);
  const long steps = static_cast<long>(seconds * 1000.0);
  const long evals0 = plant.dynamics_evaluations();
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < steps; ++k) plant.Step(Control(model, data, motion, plant.state().time, plant.state()));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {wall / static_cast<double>(steps) * 1e6, seconds / wall,
          static_cast<double>(plant.dynamics_evaluations() - evals0) / static_cast<double>(steps)};
}

// M, Cᵀq̇ and g at one state, as an observer evaluates them per sample [µs].
double ModelCost(const ChainModel& model) {
  ChainData data(model);
  const int n = model.num_joints();
  JointVector q = JointVector::Constant(n, 0.3), qd = JointVector::Constant(n, 0.5);
  const int reps = 20000;
  double sink = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < reps; ++k) {
    q[0] += 1e-6;
    sink += (MassMatrix(model, data, q) * qd).sum() + CoriolisTransposeTimesVelocity(model, data, q, qd).sum() +
            GravityTorque(model, data, q).sum();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (sink == 42.0) std::printf(" ");
  return wall / reps * 1e6;
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 5.0;
  std::vector<std::string> robots;
  for (int i = 2; i < argc; ++i) robots.emplace_back(argv[i]);
  if (robots.empty()) {
    for (const auto& e : std::filesystem::directory_iterator(std::string(CDI_SOURCE_DIR) + "/config/robots")) {
      if (e.path().extension() == ".yaml") robots.push_back(e.path().string());
    }
    std::sort(robots.begin(), robots.end());
  }
  std::printf("command: %s %.1f", argv[0], seconds);
  for (int i = 2; i < argc; ++i) std::printf(" %s", argv[i]);
  std::printf("\n%-22s %-6s %3s %-16s %9s %9s %7s %12s\n", "robot", "kind", "n", "plant", "us/step", "RT", "evals",
              "model us/smp");
  std::printf(
      "(RT: simulated / wall time; evals: forward-dynamics evaluations per 1 ms step; model us/smp:\n"
      " Pinocchio M, C^T qd and g at one state)\n");
  const PlantOptions options[] = {PlantOptions{}, PlantOptions{1e-3, 1e-4, PlantIntegrator::kRungeKutta2}};
  const char* option_names[] = {"rk-merson 1e-9", "rk2 1e-4"};
  for (const char* arm_name : {"rigid_2link", "flexible_2link"}) {
    const ArmModel arm = LoadArmModel(std::string(CDI_SOURCE_DIR) + "/config/arms/" + arm_name + ".yaml");
    const SerialChain chain = ToSerialChain(arm);
    const ChainModel model(chain);
    const Motion motion = MotionFor(chain);
    for (int o = 0; o < 2; ++o) {
      SimbodyChainPlant plant(chain, {}, std::nullopt, options[o]);
      const Row b = RunLoop(plant, model, motion, seconds);
      std::printf("%-22s %-6s %3d %-16s %9.2f %9.1f %7.1f %12.2f\n", arm_name, arm.flexible ? "flex" : "rigid",
                  chain.num_joints(), option_names[o], b.us_per_step, b.real_time, b.evals, ModelCost(model));
    }
  }
  for (const std::string& path : robots) {
    const SerialChain chain = LoadRobot(path);
    const ChainModel model(chain);
    const Motion motion = MotionFor(chain);
    for (int o = 0; o < 2; ++o) {
      SimbodyChainPlant plant(chain, {}, std::nullopt, options[o]);
      const Row r = RunLoop(plant, model, motion, seconds);
      std::printf("%-22s %-6s %3d %-16s %9.2f %9.1f %7.1f %12.2f\n",
                  std::filesystem::path(path).stem().string().c_str(), chain.flexible ? "flex" : "rigid",
                  chain.num_joints(), option_names[o], r.us_per_step, r.real_time, r.evals, ModelCost(model));
    }
  }
  std::printf("\nsweep run throughput: RunClosedLoop, six detectors, realistic encoders, rk2 1e-4, %.1f s\n", seconds);
  std::printf("%-22s %3s %12s %12s\n", "arm", "n", "wall [s]", "sim/wall");
  const std::string src = CDI_SOURCE_DIR;
  const char* detectors[] = {"first_order",  "second_order", "second_order_low_gain",
                             "momentum_glr", "sliding_mode", "kalman"};
  for (const char* file :
       {"arms/rigid_2link.yaml", "arms/flexible_2link.yaml", "robots/panda.yaml", "robots/panda_flexible.yaml"}) {
    ClosedLoopSetup s;
    s.arm = LoadArm(src + "/config/" + file);
    s.sensor = LoadSensorProfile(src + "/config/sensors/realistic.yaml");
    s.tracking = LoadTrackingGains(
        src + "/config/controllers/" + (s.arm.is_planar() ? "tracking.yaml" : "robot_tracking.yaml"), s.arm);
    for (const char* d : detectors) {
      s.observers.push_back(LoadObserverConfig(src + "/config/observers/" + d + ".yaml", s.arm.num_joints()));
    }
    s.plant = options[1];
    s.scenario = FreeMotion(s.arm.num_joints(), 0.0, seconds);
    if (s.arm.is_planar()) {
      s.scenario.trajectory.kind = Trajectory::Kind::kSinusoid;
      s.scenario.trajectory.amplitude = JointVector::Constant(2, 0.8);
      s.scenario.trajectory.frequency = JointVector::Constant(2, 0.4);
    } else {
      s.scenario.trajectory = ReachableCalibrationMoves(s.arm, 1, 7)[0];
    }
    const auto t0 = std::chrono::steady_clock::now();
    const ClosedLoopTrace tr = RunClosedLoop(s);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%-22s %3d %12.2f %12.1f\n", std::filesystem::path(file).stem().string().c_str(), s.arm.num_joints(),
                wall, tr.t.back() / wall);
  }
  return 0;
}
