/// cdi-bench-glr — the position-based GLR detector (config/observers/
/// momentum_glr.yaml, observer/momentum_glr.h) on the paper's cases with the
/// realistic sensor profile, beside the statistical limit and the shipped
/// low-gain observer; and its update cost. In process (cdi::sim), the
/// default plant, model error +3 % mass; seeds as the paper job: calibration
/// 101 and 102 on the paper's 2 rad/s motion (cdi::sim::Calibrate, r0 table),
/// evaluation seed 7. False alarms: `free_minutes` of collision-free runs of
/// the same motion with seeds 1000.. (latch episodes after the hold-off).
/// Usage: build/bench/cdi-bench-glr [free_minutes=10] [target_rate_per_hour=0]
///   (a target rate > 0 calibrates by extreme values, CalibrationSpec)
#include <chrono>
#include <cstdio>
#include <string>

#include "cdi/sim/calibration.h"
#include "cdi/sweep/statistical_limit.h"

using namespace cdi::model;
using namespace cdi::observer;
using namespace cdi::plant;
using namespace cdi::reaction;
using namespace cdi::sim;
using namespace cdi::sweep;

namespace {

std::string Src(const std::string& p) { return std::string(CDI_SOURCE_DIR) + "/" + p; }

// Latch episodes after the hold-off in a collision-free trace.
int FalseAlarms(const ClosedLoopTrace& tr, std::size_t i, const Threshold& th, double* exposure) {
  ResidualEvaluator evaluator(th, 2);
  const ObserverTrace& o = tr.observers[i];
  int n = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    n += evaluator.Update(tr.t[k], tr.q[k], tr.qd[k], o.r[k], o.band_scale[k], o.statistic[k]);
    evaluator.ReleaseEndedEpisode();
    if (tr.t[k] >= th.active_after) *exposure += 1e-3;
  }
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  const int free_minutes = argc > 1 ? std::atoi(argv[1]) : 10;
  const double target = argc > 2 ? std::atof(argv[2]) : 0.0;
  std::printf(
      "cdi-bench-glr %d %g  (realistic sensors, paper motion 2 rad/s, +3 %% mass error; limit at 1/h; "
      "calibration: %s)\n",
      free_minutes, target, target > 0 ? "target rate" : "margin rule");
  std::printf("%-9s %-4s %-22s %9s %9s %7s %5s %5s %9s\n", "arm", "case", "detector", "delay[ms]", "limit[ms]", "ratio",
              "link", "FA", "FA hours");
  const char* names[] = {"second_order_low_gain", "momentum_glr"};
  for (const char* arm : {"rigid_2link", "flexible_2link"}) {
    ClosedLoopSetup base;
    base.arm = LoadArmModel(Src("config/arms/" + std::string(arm) + ".yaml"));
    base.sensor = LoadSensorProfile(Src("config/sensors/realistic.yaml"));
    base.tracking = LoadTrackingGains(Src("config/controllers/tracking.yaml"), base.arm);
    for (const char* o : names)
      base.observers.push_back(LoadObserverConfig(Src(std::string("config/observers/") + o + ".yaml"), 2));
    CalibrationSpec spec;
    spec.speeds = {2.0};
    spec.table_speed = 2.0;
    spec.target_rate_per_hour = target;
    const std::vector<Threshold> th = CalibrateAll(base, spec);
    int fa[2] = {0, 0};
    double hours[2] = {0, 0};
    for (int i = 0; i < free_minutes; ++i) {
      ClosedLoopSetup s = base;
      s.scenario = FreeMotion(2, 2.0, 60.0);
      s.seed = 1000 + static_cast<std::uint64_t>(i);
      s.thresholds = th;  // the detectors run the model their thresholds were fitted with
      const ClosedLoopTrace tr = RunClosedLoop(s);
      for (std::size_t d = 0; d < 2; ++d) fa[d] += FalseAlarms(tr, d, th[d], &hours[d]);
    }
    for (const char* c : {"a", "b"}) {
      ClosedLoopSetup s = base;
      s.scenario = LoadScenario(Src(std::string("config/scenarios/paper_case_") + c + ".yaml"), s.arm);
      s.seed = 7;
      s.duration = 6.5;
      s.thresholds = th;
      const ClosedLoopTrace tr = RunClosedLoop(s);
      ClosedLoopSetup ideal = s;
      ideal.sensor = SensorProfile{};
      ideal.thresholds.clear();
      const ClosedLoopTrace forced = RunClosedLoop(ideal);
      ideal.scenario.forces.clear();
      const ClosedLoopTrace twin = RunClosedLoop(ideal);
      std::vector<Eigen::VectorXd> delta;
      std::size_t onset = 0;
      for (std::size_t k = 0; k < forced.t.size(); ++k) {
        Eigen::VectorXd d(s.arm.flexible() ? 4 : 2);
        d.head(2) = forced.q[k] - twin.q[k];
        if (s.arm.flexible()) d.tail(2) = forced.theta[k] - twin.theta[k];
        delta.push_back(d);
        if (onset == 0 && forced.force_link[k]) onset = k;
      }
      const double limit =  // −1 printed where it is not reached
          LimitDelays(forced.t, delta, onset, EncoderNoiseStd(s.sensor), {MatchedFilterThreshold(1.0, 1000.0)})[0]
              .value_or(-1.0);
      for (std::size_t d = 0; d < 2; ++d) {
        const Detection& det = tr.observers[d].detection;
        const double delay = det.collision ? *det.collision_time - tr.t[onset] : -1;
        std::printf("%-9s %-4s %-22s %9.1f %9.1f %7.2f %5d %5d %9.2f\n", arm, c, names[d], delay * 1e3, limit * 1e3,
                    delay / limit, det.collision_link.value_or(-1) + 1, fa[d], hours[d] / 3600);
      }
    }
  }
  const ArmModel arm = LoadArmModel(Src("config/arms/rigid_2link.yaml"));
  const ObserverConfig cfg = LoadObserverConfig(Src("config/observers/momentum_glr.yaml"), 2);
  ResidualDetector glr(cfg, arm, 1e-3);
  MeasuredState x;
  x.q = x.qd = x.theta = x.thetad = x.tau_motor = x.tau_elastic = JointVector::Zero(2);
  const int n = 200000;
  const auto t0 = std::chrono::steady_clock::now();
  double sink = 0;
  for (int k = 0; k < n; ++k) {
    x.step = k;
    x.time = k * 1e-3;
    x.q = JointVector::Constant(2, 2e-3 * k);
    x.qd = JointVector::Constant(2, 2.0);
    sink += glr.Update(x)[0];
  }
  const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / n;
  std::printf("momentum_glr update cost: %.2f us%s\n", us, sink == 1.2345 ? " " : "");
  return 0;
}
