/// cdi-bench-observer — observer update cost per step, and detection delay
/// and isolation for the paper's cases A and B, both arms, both observers,
/// noise-free and with the realistic sensor profile. In process (the same
/// libraries as the LCM processes), thresholds calibrated on the paper's
/// 2 rad/s motion (r0 table, seeds 101 and 102), evaluated with seed 7.
/// Model error: the observers' masses +3 % (config/observers/), identified
/// away by the calibration (CalibrationSpec::identify_model).
/// Usage: build/bench/cdi-bench-observer
#include <chrono>
#include <cstdio>
#include <string>

#include "cdi/plant/simbody_chain.h"
#include "cdi/sim/calibration.h"

using namespace cdi::model;
using namespace cdi::observer;
using namespace cdi::plant;
using namespace cdi::reaction;
using namespace cdi::sim;

namespace {

std::string Src(const std::string& p) { return std::string(CDI_SOURCE_DIR) + "/" + p; }

constexpr const char* kDetectors[] = {"first_order",  "second_order", "second_order_low_gain",
                                      "momentum_glr", "sliding_mode", "kalman"};

ClosedLoopSetup Base(const std::string& arm, const std::string& sensor) {
  ClosedLoopSetup s;
  s.arm = LoadArmModel(Src("config/arms/" + arm + ".yaml"));
  s.sensor = LoadSensorProfile(Src("config/sensors/" + sensor + ".yaml"));
  s.tracking = LoadTrackingGains(Src("config/controllers/tracking.yaml"), s.arm);
  for (const char* o : kDetectors) {
    s.observers.push_back(LoadObserverConfig(Src(std::string("config/observers/") + o + ".yaml"), 2));
  }
  return s;
}

}  // namespace

int main(int, char** argv) {
  std::printf("command: %s\n\n", argv[0]);
  // 1. Update cost on a recorded measured stream (rigid arm, case A).
  {
    ClosedLoopSetup s = Base("rigid_2link", "ideal");
    s.scenario = LoadScenario(Src("config/scenarios/paper_case_a.yaml"), s.arm);
    s.observers.clear();
    SimbodyChainPlant plant(s.arm, s.scenario, s.plant);
    std::printf("detector update cost (rigid arm, 10000 samples, best of 20 passes; issue target <= 2 us):\n");
    for (const char* name : kDetectors) {
      const ObserverConfig c = LoadObserverConfig(Src(std::string("config/observers/") + name + ".yaml"), 2);
      std::vector<MeasuredState> xs;
      for (int k = 0; k < 10000; ++k) {
        MeasuredState x;
        x.step = k;
        x.time = k * 1e-3;
        x.q = JointVector::Constant(2, 2.0 * x.time);
        x.qd = x.thetad = JointVector::Constant(2, 2.0);
        x.theta = x.q;
        x.tau_motor = x.tau_elastic = JointVector::Constant(2, 1.0);
        xs.push_back(x);
      }
      double best = 1e9;
      for (int pass = 0; pass < 20; ++pass) {
        ResidualDetector o(c, s.arm, 1e-3);
        const auto t0 = std::chrono::steady_clock::now();
        double sink = 0;
        for (const auto& x : xs) sink += o.Update(x)[0] + o.statistic();
        const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
        best = std::min(best, us / 10000.0);
        if (sink == 12345.678) std::printf(" ");
      }
      std::printf("  %-22s %.3f µs/update (best pass)\n", name, best);
    }
  }
  // 2. Detection delay and isolation.
  std::printf("\ndetection (force at 6.000 s; delay = first latched sample − 6 s; 1 kHz):\n");
  std::printf("%-15s %-9s %-4s %-22s %9s %10s %8s %8s\n", "arm", "sensor", "case", "observer", "detected", "delay[ms]",
              "link", "true");
  for (const char* arm : {"rigid_2link", "flexible_2link"}) {
    for (const char* sensor : {"ideal", "realistic"}) {
      ClosedLoopSetup base = Base(arm, sensor);
      CalibrationSpec spec;
      spec.speeds = {2.0};
      spec.table_speed = 2.0;
      std::vector<Threshold> th;
      for (std::size_t o = 0; o < base.observers.size(); ++o) th.push_back(Calibrate(base, o, spec));
      for (const char* sc : {"a", "b"}) {
        ClosedLoopSetup e = base;
        e.scenario = LoadScenario(Src(std::string("config/scenarios/paper_case_") + sc + ".yaml"), e.arm);
        e.thresholds = th;
        e.seed = 7;
        const ClosedLoopTrace tr = RunClosedLoop(e);
        for (std::size_t o = 0; o < e.observers.size(); ++o) {
          const Detection& d = tr.observers[o].detection;
          std::printf("%-15s %-9s %-4s %-22s %9s %10.1f %8d %8d\n", arm, sensor, sc, e.observers[o].name.c_str(),
                      d.collision ? "yes" : "no", d.collision ? (*d.collision_time - 6.0) * 1e3 : -1.0,
                      d.collision_link.value_or(-1) + 1, e.scenario.forces[0].link + 1);
        }
      }
    }
  }
  return 0;
}
