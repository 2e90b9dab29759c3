/// cdi-bench-glr-times — the GLR's update cost (config/observers/
/// momentum_glr.yaml and momentum_glr_ramp.yaml, with its ramp and still banks;
/// observer/momentum_glr.h) on the nominal grid and off it: samples 0.5–9 ms apart (every window solved for its times)
/// and a 1 kHz grid losing 2 % of its samples with every lost sample a long interval (long_interval 1.5 ms: nuisance
/// columns). A 2-link arm and the Panda (7 joints), friction compensation on, a sinusoidal motion with encoder noise
/// and the arm at rest (where the still bank's windows are tested too); `armed` is the share of updates whose g came
/// from a window. Usage: build/bench/cdi-bench-glr-times [updates=200000]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "cdi/model/arm.h"
#include "cdi/observer/observer_config.h"

using namespace cdi::model;
using namespace cdi::observer;

namespace {

std::string Src(const std::string& p) { return std::string(CDI_SOURCE_DIR) + "/" + p; }

}  // namespace

int main(int argc, char** argv) {
  const int updates = argc > 1 ? std::atoi(argv[1]) : 200000;
  std::printf("cdi-bench-glr-times %d\n", updates);
  std::printf("%-18s %-14s %-8s %-22s %12s %8s\n", "config", "arm", "motion", "sample times", "us/update", "armed");
  for (const char* config : {"momentum_glr", "momentum_glr_ramp"}) {
    const ObserverConfig shipped = LoadObserverConfig(Src(std::string("config/observers/") + config + ".yaml"), 2);
    for (const char* path : {"config/arms/rigid_2link.yaml", "config/robots/panda.yaml"}) {
      const Arm arm = LoadArm(Src(path));
      const int n = arm.num_joints();
      for (int mode = 0; mode < 6; ++mode) {
        const bool at_rest = mode >= 3;
        const int times_mode = mode % 3;
        MomentumGlrConfig c = shipped.glr;
        if (times_mode == 2) c.long_interval = 1.5e-3;
        MomentumGlr glr(arm, c, true, 1e-3);
        std::mt19937 rng(1);
        std::uniform_real_distribution<double> jitter(0.5e-3, 9e-3), u(0.0, 1.0);
        std::normal_distribution<double> noise(0.0, c.noise_std);
        std::vector<double> times(static_cast<std::size_t>(updates));
        double t = 0.0;
        for (double& ti : times) {
          ti = t;
          t += times_mode == 0 ? 1e-3 : times_mode == 1 ? jitter(rng) : (u(rng) < 0.02 ? 2e-3 : 1e-3);
        }
        if (times_mode == 0) {  // the grid as the recorder stamps it
          for (std::size_t k = 0; k < times.size(); ++k) times[k] = static_cast<double>(k) * 1e-3;
        }
        MeasuredState x;
        x.q = x.qd = x.theta = x.thetad = x.tau_motor = x.tau_elastic = JointVector::Zero(n);
        std::chrono::duration<double> spent{};
        long armed = 0;
        double sink = 0.0;
        for (std::size_t k = 0; k < times.size(); ++k) {
          x.step = static_cast<long>(k);
          x.time = times[k];
          for (int j = 0; j < n; ++j) {
            x.q[j] = 0.3 + (at_rest ? 0.0 : 0.5 * std::sin(2.0 * x.time + j)) + noise(rng);
            x.qd[j] = at_rest ? 0.0 : std::cos(2.0 * x.time + j);
          }
          const auto t0 = std::chrono::steady_clock::now();
          sink += glr.Update(x);
          spent += std::chrono::steady_clock::now() - t0;
          armed += glr.armed();
        }
        std::printf(
            "%-18s %-14s %-8s %-22s %12.2f %7.1f%%%s\n", config, arm.name().c_str(), at_rest ? "at rest" : "moving",
            times_mode == 0   ? "1 kHz grid"
            : times_mode == 1 ? "0.5-9 ms apart"
                              : "1 kHz, 2 % lost",
            spent.count() / updates * 1e6, 100.0 * static_cast<double>(armed) / updates, sink == 1.2345 ? " " : "");
      }
    }
  }
  return 0;
}
