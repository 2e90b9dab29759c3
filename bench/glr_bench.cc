/// cdi-bench-glr — the position-based GLR detector (observer/momentum_glr.h)
/// on the paper's cases with the realistic sensor profile, beside the
/// statistical limit and the shipped low-gain observer; and its update cost.
/// In process (cdi::sim), rk-merson plant as in the paper job, model error
/// +3 % mass (config/observers/), seeds as the paper job: calibration 101 and
/// 102 on the paper's 2 rad/s motion (8 s, settle 1.5 s), evaluation seed 7.
/// Threshold rule, the shipped one: h = 1.2 × the largest g after the settle.
/// False alarms: `free_minutes` of collision-free runs of the same motion
/// with seeds 1000.. (never the calibration's).
/// Usage: build/bench/cdi-bench-glr [free_minutes=10]
#include <chrono>
#include <cstdio>
#include <string>

#include "cdi/sim/calibration.h"
#include "cdi/sweep/statistical_limit.h"

using namespace cdi;

namespace {

std::string Src(const std::string& p) { return std::string(CDI_SOURCE_DIR) + "/" + p; }

ClosedLoopSetup Base(const std::string& arm) {
  ClosedLoopSetup s;
  s.arm = LoadArmModel(Src("config/arms/" + arm + ".yaml"));
  s.sensor = LoadSensorProfile(Src("config/sensors/realistic.yaml"));
  s.tracking = LoadTrackingGains(Src("config/controllers/tracking.yaml"), s.arm.num_joints());
  s.observers.push_back(LoadObserverConfig(Src("config/observers/second_order_low_gain.yaml"), 2));
  s.glr.push_back(MomentumGlrConfig{});
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const double free_minutes = argc > 1 ? std::atof(argv[1]) : 10.0;
  std::printf("cdi-bench-glr %g  (realistic sensors, paper motion 2 rad/s, +3 %% mass error)\n", free_minutes);
  std::printf("%-9s %-4s %-22s %9s %9s %9s %6s %5s %12s\n", "arm", "case", "detector", "delay[ms]", "limit[ms]",
              "ratio", "link", "FA", "FA hours");
  for (const char* arm : {"rigid_2link", "flexible_2link"}) {
    ClosedLoopSetup base = Base(arm);
    // Calibrate: the GLR's h and the low-gain observer's band (r0 table along the motion).
    double gmax = 0.0;
    for (std::uint64_t seed : {101u, 102u}) {
      ClosedLoopSetup s = base;
      s.scenario = FreeMotion(2, 2.0, 8.0);
      s.seed = seed;
      const ClosedLoopTrace tr = RunClosedLoop(s);
      for (std::size_t k = 0; k < tr.t.size(); ++k) {
        if (tr.t[k] >= 1.5) gmax = std::max(gmax, tr.glr[0].statistic[k]);
      }
    }
    const double h = 1.2 * gmax;
    CalibrationSpec spec;
    spec.speeds = {2.0};
    spec.table_speed = 2.0;
    const Threshold band = Calibrate(base, 0, spec);
    // False alarms of the GLR on fresh seeds (latch episodes after the settle).
    int fa = 0;
    double fa_seconds = 0.0;
    for (int i = 0; i < static_cast<int>(free_minutes); ++i) {
      ClosedLoopSetup s = base;
      s.scenario = FreeMotion(2, 2.0, 60.0);
      s.seed = 1000 + static_cast<std::uint64_t>(i);
      const ClosedLoopTrace tr = RunClosedLoop(s);
      bool above = false;
      for (std::size_t k = 0; k < tr.t.size(); ++k) {
        if (tr.t[k] < 1.5) continue;
        fa_seconds += 1e-3;
        const bool now = tr.glr[0].statistic[k] > h;
        fa += now && !above;
        above = now;
      }
    }
    for (const char* c : {"a", "b"}) {
      ClosedLoopSetup s = base;
      s.scenario = LoadScenario(Src(std::string("config/scenarios/paper_case_") + c + ".yaml"), s.arm);
      s.seed = 7;
      s.duration = 6.5;
      s.thresholds = {band};
      const ClosedLoopTrace tr = RunClosedLoop(s);
      // The limit: noise-free runs with and without the force.
      ClosedLoopSetup ideal = s;
      ideal.sensor = SensorProfile{};
      ideal.thresholds.clear();
      const ClosedLoopTrace forced = RunClosedLoop(ideal);
      ideal.scenario.forces.clear();
      const ClosedLoopTrace twin = RunClosedLoop(ideal);
      std::vector<Eigen::VectorXd> delta;
      std::size_t onset = 0;
      for (std::size_t k = 0; k < forced.t.size(); ++k) {
        Eigen::VectorXd d(s.arm.flexible ? 4 : 2);
        d.head(2) = forced.q[k] - twin.q[k];
        if (s.arm.flexible) d.tail(2) = forced.theta[k] - twin.theta[k];
        delta.push_back(d);
        if (onset == 0 && forced.force_link[k] >= 0) onset = k;
      }
      const double limit = LimitDelays(forced.t, delta, onset, EncoderNoiseStd(s.sensor),
                                       {MatchedFilterThreshold(1.0, 1000.0)})[0];
      // GLR: first g > h at or after the onset (none before: counted as a false alarm).
      double glr_delay = -1;
      int glr_link = -1, early = 0;
      for (std::size_t k = 0; k < tr.t.size(); ++k) {
        if (tr.t[k] < 1.5 || tr.glr[0].statistic[k] <= h) continue;
        if (k < onset) {
          ++early;
          continue;
        }
        glr_delay = tr.t[k] - tr.t[onset];
        const JointVector& z2 = tr.glr[0].significance[k];
        glr_link = z2[1] > h ? 2 : 1;  // eq. 14 on the per-joint significance; else link 1
        if (z2[1] <= h && z2[0] <= h) glr_link = z2[1] > z2[0] ? 2 : 1;
        break;
      }
      const Detection& d = tr.observers[0].detection;
      const double obs_delay = d.collision ? d.collision_time - tr.t[onset] : -1;
      std::printf("%-9s %-4s %-22s %9.1f %9.1f %9.2f %6d %5d %12.2f   (h = %.1f, early %d)\n", arm, c,
                  "momentum_glr", glr_delay * 1e3, limit * 1e3, glr_delay / limit, glr_link, fa, fa_seconds / 3600,
                  h, early);
      std::printf("%-9s %-4s %-22s %9.1f %9.1f %9.2f %6d\n", arm, c, "second_order_low_gain", obs_delay * 1e3,
                  limit * 1e3, obs_delay / limit, d.collision_link + 1);
    }
  }
  // Update cost.
  const ArmModel arm = LoadArmModel(Src("config/arms/rigid_2link.yaml"));
  MomentumGlr glr(arm, MomentumGlrConfig{}, true, 1e-3);
  MeasuredState x;
  x.q = x.qd = x.theta = x.thetad = x.tau_motor = x.tau_elastic = JointVector::Zero(2);
  const int n = 200000;
  const auto t0 = std::chrono::steady_clock::now();
  double sink = 0;
  for (int k = 0; k < n; ++k) {
    x.step = k;
    x.time = k * 1e-3;
    x.q[0] = 2e-3 * k;
    x.q[1] = 2e-3 * k;
    x.qd = JointVector::Constant(2, 2.0);
    sink += glr.Update(x);
  }
  const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / n;
  std::printf("momentum_glr update cost: %.2f us (windows 4, 8, 16, 32; baseline 48)%s\n", us, sink < -1 ? "" : "");
  return 0;
}
