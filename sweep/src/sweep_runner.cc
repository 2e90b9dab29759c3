#include "cdi/sweep/sweep_runner.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <limits>
#include <mutex>
#include <thread>

#include "cdi/common/atomic_file.h"
#include "cdi/observer/monitor.h"
#include "cdi/sim/closed_loop.h"
#include "cdi/sweep/statistical_limit.h"
#include "sweep_columns.h"

namespace cdi::sweep {

using common::WriteFileAtomically;
using model::Arm;
using model::ChainDynamics;
using model::JointVector;
using observer::Detection;
using observer::IsolationOptions;
using observer::ObserverConfig;
using observer::ResidualEvaluator;
using observer::Threshold;
using plant::SensorProfile;
using sim::CalibrateAll;
using sim::CalibrateAllAtRates;
using sim::CalibrationRunCount;
using sim::CalibrationSpec;
using sim::ClosedLoopSetup;
using sim::ClosedLoopTrace;
using sim::ObserverTrace;
using sim::RunClosedLoop;
namespace {

constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

double Now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// Runs fn(i) for i in [0, n) on `jobs` threads; the calling thread reports
// progress(done) about once a second. The first exception is rethrown.
void ParallelFor(std::size_t n, int jobs, const std::function<void(std::size_t)>& fn,
                 const std::function<void(std::size_t)>& progress) {
  std::atomic<std::size_t> next{0}, done{0};
  std::exception_ptr error;
  std::mutex mutex;
  std::condition_variable cv;
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < n;) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        next = n;
      }
      ++done;
      cv.notify_one();
    }
  };
  std::vector<std::thread> threads;
  const int count = std::max(1, std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(n, 1))));
  for (int j = 0; j < count; ++j) threads.emplace_back(worker);
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (done.load() < n && !error) {
      cv.wait_for(lock, std::chrono::seconds(1));
      if (progress && done.load() < n) progress(done.load());
    }
  }
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
}

struct Outcome {  // as SweepRow
  bool detected = false;
  std::optional<double> delay;
  std::optional<int> latch_link, isolated_link;
  int false_alarms = 0;
  double exposure = 0;
  std::optional<double> force_error_latch, force_error_settled, force_at_latch;
};

// One detector at one band on one recorded run (see the header for the rules);
// `window`: the profile's (ProfileWindow).
Outcome Evaluate(const ClosedLoopTrace& tr, std::size_t obs, const Threshold& th, ChainDynamics& model,
                 std::size_t onset, const SweepCollisions& c, double window, const IsolationOptions& isolation,
                 double dt) {
  Outcome o;
  ResidualEvaluator evaluator(th, model.num_joints(), isolation, &model);
  const ObserverTrace& ot = tr.observers[obs];
  double settle_at = -1;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double t = tr.t[k];
    const JointVector& r = ot.r[k];
    const bool latched = evaluator.Update(t, tr.q[k], tr.qd[k], r, ot.band_scale[k], ot.statistic[k]);
    const Detection& d = evaluator.detection();
    if (onset == kNone || k < onset) {
      if (t >= th.active_after) o.exposure += dt;
      if (latched) ++o.false_alarms;
      evaluator.ReleaseEndedEpisode();  // re-arm after the episode
      continue;
    }
    const double since = t - tr.t[onset];
    if (!o.detected) {
      if (since > window) break;
      if (!latched) continue;
      o.detected = true;
      o.delay = since;
      o.latch_link = d.latch_link;
      o.force_at_latch = tr.force_world[k].norm();
      o.force_error_latch = (d.force_estimate - tr.force_world[k]).norm();
      settle_at = t + c.settle_estimate;
    }
    if (t >= settle_at - 1e-9 || k + 1 == tr.t.size()) {
      o.isolated_link = d.collision_link;
      o.force_error_settled = (evaluator.EstimateForce(tr.q[k], *d.collision_link, r) - tr.force_world[k]).norm();
      break;
    }
  }
  return o;
}

// Of the samples at or after the threshold's active_after, the share on
// which the detector is armed: every edge of its band finite (the sweep
// holds no detector off otherwise). Empty without such a sample.
std::optional<double> ArmedFraction(const ClosedLoopTrace& tr, std::size_t obs, const Threshold& th) {
  const ObserverTrace& ot = tr.observers[obs];
  JointVector lo, hi;
  std::size_t active = 0, armed = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    if (tr.t[k] < th.active_after) continue;
    ++active;
    th.Band(tr.t[k], tr.qd[k], ot.band_scale[k], &lo, &hi);
    if ((hi - lo).allFinite()) ++armed;
  }
  if (active == 0) return std::nullopt;
  return static_cast<double>(armed) / static_cast<double>(active);
}

std::size_t OnsetIndex(const ClosedLoopTrace& tr) {
  for (std::size_t k = 0; k < tr.force_link.size(); ++k) {
    if (tr.force_link[k]) return k;
  }
  return kNone;
}

}  // namespace

double CalibrationSimulatedSeconds(const SweepSpec& spec) {
  double seconds = 0.0;
  for (std::size_t a = 0; a < spec.arms.size(); ++a) {
    const CalibrationSpec c = ArmCalibration(spec, static_cast<int>(a));
    seconds +=
        static_cast<double>(spec.model_errors.size() * spec.sensors.size() * CalibrationRunCount(c)) * c.duration;
  }
  return seconds;
}

Threshold ScaledThreshold(const Threshold& th, double scale) {
  Threshold out = th;
  out.k4 *= scale;
  out.k5 *= scale;
  out.joint_limit *= scale * scale;  // its band is ±√limit: the half-width scales by `scale`
  return out;
}

ClosedLoopSetup ItemSetup(const SweepSpec& spec, const SweepItem& it, int sensor) {
  const SweepArm& arm = spec.arms[static_cast<std::size_t>(it.arm)];
  ClosedLoopSetup s;
  s.arm = arm.arm;
  s.tracking = arm.tracking;
  s.scenario = ItemScenario(spec, it);
  s.sensor = spec.sensors[static_cast<std::size_t>(sensor)].profile;
  s.seed = it.kind == SweepItem::Kind::kFree ? it.seed : it.seed + static_cast<std::uint64_t>(sensor);
  s.plant = spec.plant;
  s.duration = it.duration;
  s.observers = ItemDetectors(spec, it.arm, it.model_error, sensor);
  s.isolation = spec.isolation;
  return s;
}

SweepThresholds CalibrateSweep(const SweepSpec& spec, int jobs, double* simulated) {
  return CalibrateSweepAtTargets(spec, jobs, simulated).front();
}

std::vector<SweepThresholds> CalibrateSweepAtTargets(const SweepSpec& spec, int jobs, double* simulated) {
  const std::size_t na = spec.arms.size(), ne = spec.model_errors.size(), ns = spec.sensors.size();
  const std::size_t nt = std::max<std::size_t>(spec.target_rates_per_hour.size(), 1);
  std::vector<SweepThresholds> th(nt, SweepThresholds(na, std::vector<std::vector<std::vector<Threshold>>>(
                                                              ne, std::vector<std::vector<Threshold>>(ns))));
  ParallelFor(
      na * ne * ns, jobs,
      [&](std::size_t i) {
        const std::size_t a = i / (ne * ns), e = (i / ns) % ne, s = i % ns;
        ClosedLoopSetup setup;
        setup.arm = spec.arms[a].arm;
        setup.tracking = spec.arms[a].tracking;
        setup.sensor = spec.sensors[s].profile;
        setup.plant = spec.plant;
        setup.observers = ItemDetectors(spec, static_cast<int>(a), static_cast<int>(e), static_cast<int>(s));
        const CalibrationSpec calibration = ArmCalibration(spec, static_cast<int>(a));
        if (spec.target_rates_per_hour.empty()) {
          th[0][a][e][s] = CalibrateAll(setup, calibration);
        } else {
          std::vector<std::vector<Threshold>> at = CalibrateAllAtRates(setup, calibration, spec.target_rates_per_hour);
          for (std::size_t t = 0; t < nt; ++t) th[t][a][e][s] = std::move(at[t]);
        }
      },
      nullptr);
  if (simulated) *simulated += CalibrationSimulatedSeconds(spec);
  return th;
}

std::vector<SweepRow> RunItem(const SweepSpec& spec, const SweepThresholds& thresholds, const SweepItem& it,
                              double* simulated) {
  return RunItem(spec, std::vector<SweepThresholds>{thresholds}, it, simulated);
}

std::vector<SweepRow> RunItem(const SweepSpec& spec, const std::vector<SweepThresholds>& by_target, const SweepItem& it,
                              double* simulated) {
  const SweepThresholds& thresholds = by_target.at(0);
  const Arm& arm = spec.arms[static_cast<std::size_t>(it.arm)].arm;
  const double dt = spec.plant.control_period;
  std::vector<ObserverConfig> detectors = ItemDetectors(spec, it.arm, it.model_error, 0);  // models only
  std::vector<ChainDynamics> models;  // each detector's model, for its force estimates
  for (const ObserverConfig& d : detectors) models.emplace_back(d.Model(arm));
  std::vector<double> z;
  for (double rate : spec.limit_rates_per_hour) z.push_back(MatchedFilterThreshold(rate, 1.0 / dt));

  std::vector<int> sensors;
  if (it.kind == SweepItem::Kind::kFree) {
    sensors.push_back(it.sensor.value());
  } else {
    for (int s = 0; s < static_cast<int>(spec.sensors.size()); ++s) sensors.push_back(s);
  }
  std::vector<ClosedLoopTrace> traces;
  for (int s : sensors) {
    ClosedLoopSetup setup = ItemSetup(spec, it, s);
    // The calibrated model-error compensation of each detector (the loop is
    // run without thresholds: they are applied afterwards, at every scale).
    const std::vector<Threshold>& th =
        thresholds[static_cast<std::size_t>(it.arm)][static_cast<std::size_t>(it.model_error)]
                  [static_cast<std::size_t>(s)];
    for (std::size_t d = 0; d < setup.observers.size() && d < th.size(); ++d) {
      setup.observers[d] = setup.observers[d].Identified(th[d].model_parameters);
    }
    traces.push_back(RunClosedLoop(setup));
    *simulated += it.duration;
  }

  // The limit's signal: the noise-free closed loop with and without the force
  // (a clamp's with a noisy sensor: below).
  std::vector<Eigen::VectorXd> delta, delta_all;  // angles; angles and velocities
  std::size_t limit_onset = kNone;
  bool ideal_listed = false;
  for (int s : sensors) ideal_listed = ideal_listed || spec.sensors[static_cast<std::size_t>(s)].profile.ideal();
  if (it.kind == SweepItem::Kind::kCollision && (it.profile != SweepProfile::kClamp || ideal_listed)) {
    ClosedLoopSetup ideal = ItemSetup(spec, it, 0);
    ideal.sensor = SensorProfile{};
    ideal.observers.clear();
    const ClosedLoopTrace* forced = nullptr;
    ClosedLoopTrace own;
    for (std::size_t i = 0; i < sensors.size(); ++i) {
      if (spec.sensors[static_cast<std::size_t>(sensors[i])].profile.ideal()) forced = &traces[i];
    }
    if (!forced) {
      own = RunClosedLoop(ideal);
      *simulated += it.duration;
      forced = &own;
    }
    ClosedLoopSetup twin_setup = ideal;
    twin_setup.scenario.forces.clear();
    twin_setup.scenario.has_obstacle = false;
    const ClosedLoopTrace twin = RunClosedLoop(twin_setup);
    *simulated += it.duration;
    limit_onset = OnsetIndex(*forced);
    const Eigen::Index n = arm.num_joints();
    for (std::size_t k = 0; k < forced->t.size(); ++k) {
      Eigen::VectorXd d(arm.flexible() ? 2 * n : n);
      d.head(n) = forced->q[k] - twin.q[k];
      if (arm.flexible()) d.tail(n) = forced->theta[k] - twin.theta[k];
      Eigen::VectorXd all(d.size() + n);
      all << d, forced->qd[k] - twin.qd[k];  // ideal sensors measure velocity too
      delta.push_back(d);
      delta_all.push_back(all);
    }
  }

  std::vector<SweepRow> rows;
  for (std::size_t si = 0; si < sensors.size(); ++si) {
    const int s = sensors[si];
    const ClosedLoopTrace& tr = traces[si];
    const std::size_t onset = it.kind == SweepItem::Kind::kCollision ? OnsetIndex(tr) : kNone;
    std::vector<std::optional<double>> limit(z.size()), bound(z.size());
    const SensorProfile& profile = spec.sensors[static_cast<std::size_t>(s)].profile;
    // A clamp's contact, at creep speed, starts and grows as the arm's
    // tracking error lets it, and that error follows the sensor's noise
    // (the controller's friction compensation on a noisy velocity): its
    // signal is this run's, the plant's own readings with and without the
    // obstacle under the same noise (seed), from this run's onset. The
    // noise-free pair stands for every other profile, and for the ideal
    // sensor.
    std::vector<Eigen::VectorXd> own_delta, own_delta_all;
    std::size_t own_onset = limit_onset;
    if (it.profile == SweepProfile::kClamp && it.kind == SweepItem::Kind::kCollision && !profile.ideal()) {
      ClosedLoopSetup twin_setup = ItemSetup(spec, it, s);
      twin_setup.observers.clear();
      twin_setup.scenario.has_obstacle = false;
      const ClosedLoopTrace twin = RunClosedLoop(twin_setup);
      *simulated += it.duration;
      const Eigen::Index n = arm.num_joints();
      for (std::size_t k = 0; k < tr.t.size(); ++k) {
        Eigen::VectorXd d(arm.flexible() ? 2 * n : n);
        d.head(n) = tr.q_true[k] - twin.q_true[k];
        if (arm.flexible()) d.tail(n) = tr.theta_true[k] - twin.theta_true[k];
        Eigen::VectorXd all(d.size() + n);
        all << d, tr.qd_true[k] - twin.qd_true[k];
        own_delta.push_back(d);
        own_delta_all.push_back(all);
      }
      own_onset = onset;
    }
    const std::vector<Eigen::VectorXd>& signal = own_delta.empty() ? delta : own_delta;
    const std::vector<Eigen::VectorXd>& signal_all = own_delta.empty() ? delta_all : own_delta_all;
    if (own_onset != kNone) {
      const double sigma = EncoderNoiseStd(profile), sigma_n = EncoderBoundStd(profile);
      limit = LimitDelays(traces[si].t, sigma > 0.0 ? signal : signal_all, own_onset, sigma, z);
      bound = LimitDelays(traces[si].t, sigma_n > 0.0 ? signal : signal_all, own_onset, sigma_n, z);
    }
    for (std::size_t d = 0; d < detectors.size(); ++d) {
      for (std::size_t t = 0; t < by_target.size(); ++t) {
        const Threshold& base = by_target[t][static_cast<std::size_t>(it.arm)][static_cast<std::size_t>(it.model_error)]
                                         [static_cast<std::size_t>(s)][d];
        for (std::size_t j = 0; j < spec.threshold_scales.size(); ++j) {
          const Threshold scaled = ScaledThreshold(base, spec.threshold_scales[j]);
          const Outcome o = Evaluate(tr, d, scaled, models[d], onset, spec.collisions,
                                     ProfileWindow(spec.collisions, it.profile), spec.isolation, dt);
          SweepRow r;
          r.item = it.index;
          r.collision = it.kind == SweepItem::Kind::kCollision;
          r.arm = it.arm;
          r.model_error = it.model_error;
          r.motion = it.motion;
          r.sensor = s;
          r.detector = static_cast<int>(d);
          r.scale = static_cast<int>(j);
          r.target = static_cast<int>(t);
          r.profile = it.profile;
          if (r.collision) r.link = it.link;
          r.draw = it.draw;
          r.seed = it.kind == SweepItem::Kind::kFree ? it.seed : it.seed + static_cast<std::uint64_t>(s);
          if (it.profile != SweepProfile::kObstacle && it.profile != SweepProfile::kClamp) r.magnitude = it.magnitude;
          r.point_fraction = it.point_fraction;
          r.direction_deg = it.direction_deg;
          r.azimuth_deg = it.azimuth_deg;
          if (onset != kNone) r.onset = tr.t[onset];
          r.detected = o.detected;
          r.delay = o.delay;
          r.latch_link = o.latch_link;
          r.isolated_link = o.isolated_link;
          r.false_alarms = o.false_alarms;
          r.exposure = o.exposure;
          r.force_error_latch = o.force_error_latch;
          r.force_error_settled = o.force_error_settled;
          r.force_at_latch = o.force_at_latch;
          r.armed_fraction = ArmedFraction(tr, d, scaled);
          r.limit = limit;
          r.bound = bound;
          r.simulated = it.duration;
          rows.push_back(r);
        }
      }
    }
  }
  return rows;
}

SweepResult RunSweep(const SweepSpec& spec, const SweepOptions& opt) {
  if (opt.shard_count < 1 || opt.shard_index < 0 || opt.shard_index >= opt.shard_count) {
    throw std::invalid_argument("shard " + std::to_string(opt.shard_index) + "/" + std::to_string(opt.shard_count) +
                                ": expected 0 <= i < N");
  }
  const double start = Now();
  SweepResult result;
  std::vector<SweepItem> mine;
  for (const SweepItem& it : PlanSweep(spec)) {
    if (static_cast<int>(it.index % static_cast<std::size_t>(opt.shard_count)) == opt.shard_index) mine.push_back(it);
  }
  std::atomic<double> simulated{0.0};
  double cal = 0.0;
  SweepProgress p;
  p.total = mine.size();
  bool ideal_listed = false;
  for (const SweepSensor& s : spec.sensors) ideal_listed = ideal_listed || s.profile.ideal();
  p.planned_seconds = CalibrationSimulatedSeconds(spec);
  const double noisy = static_cast<double>(
      std::count_if(spec.sensors.begin(), spec.sensors.end(), [](const SweepSensor& s) { return !s.profile.ideal(); }));
  for (const SweepItem& it : mine) {
    // A collision case: its runs and the limit's noise-free twins (a clamp's: one per noisy sensor too).
    const bool clamp = it.profile == SweepProfile::kClamp;
    const double twins = clamp ? (ideal_listed ? 1.0 : 0.0) + noisy : (ideal_listed ? 1.0 : 2.0);
    const double runs = it.kind == SweepItem::Kind::kFree ? 1.0 : static_cast<double>(spec.sensors.size()) + twins;
    p.planned_seconds += runs * it.duration;
  }
  if (opt.progress) {
    p.wall_seconds = Now() - start;
    opt.progress(p);
  }
  const double calibration_start = Now();
  result.target_thresholds = CalibrateSweepAtTargets(spec, opt.jobs, &cal);
  result.thresholds = result.target_thresholds.front();
  result.calibration_wall_seconds = Now() - calibration_start;
  result.calibration_simulated_seconds = cal;
  std::vector<std::vector<SweepRow>> rows(mine.size());
  std::vector<double> cost(mine.size(), 0.0);
  ParallelFor(
      mine.size(), opt.jobs,
      [&](std::size_t i) {
        double sim = 0.0;
        rows[i] = RunItem(spec, result.target_thresholds, mine[i], &sim);
        cost[i] = sim;
        double cur = simulated.load();
        while (!simulated.compare_exchange_weak(cur, cur + sim)) {
        }
      },
      [&](std::size_t done) {
        if (!opt.progress) return;
        p.done = done;
        p.simulated_seconds = cal + simulated.load();
        p.wall_seconds = Now() - start;
        opt.progress(p);
      });
  for (auto& r : rows) result.rows.insert(result.rows.end(), r.begin(), r.end());
  result.simulated_seconds = cal + simulated.load();
  result.wall_seconds = Now() - start;
  if (opt.progress) {
    p.done = mine.size();
    p.simulated_seconds = result.simulated_seconds;
    p.wall_seconds = result.wall_seconds;
    opt.progress(p);
  }
  return result;
}

void WriteRowsCsv(const SweepSpec& spec, const std::vector<SweepRow>& rows, const std::string& path,
                  const std::string& tool) {
  // Formatted in memory, then written the one way outputs are (atomic_file.h).
  char* buffer = nullptr;
  std::size_t size = 0;
  std::FILE* f = open_memstream(&buffer, &size);
  if (!f) throw std::runtime_error("cannot format " + path + ": out of memory");
  // The columns: sweep/report_columns.json (sweep_columns.h is generated from it).
  std::fprintf(f, "%s", sweep_columns::kAlways);
  bool spatial = false;  // an azimuth column when a spatial arm's forces have one
  for (const SweepArm& a : spec.arms) spatial = spatial || !a.arm.is_planar();
  if (spatial) std::fprintf(f, ",%s", sweep_columns::kSpatial);
  if (!spec.target_rates_per_hour.empty()) std::fprintf(f, ",%s", sweep_columns::kTargetAxis);
  for (const char* name : sweep_columns::kPerLimitRate) {
    for (double rate : spec.limit_rates_per_hour) std::fprintf(f, ",%s%.17g/h", name, rate);
  }
  std::fprintf(f, ",%s\n", sweep_columns::kLast);
  auto num = [f](double v, bool present) {
    if (present) {
      std::fprintf(f, ",%.17g", v);
    } else {
      std::fprintf(f, ",");
    }
  };
  auto opt = [&num](std::optional<double> v, bool present) { num(v.value_or(0.0), present && v.has_value()); };
  auto link = [&num](std::optional<int> v, bool present) { num(v.value_or(-1) + 1, present && v.has_value()); };
  for (const SweepRow& r : rows) {
    static const char* kKinds[] = {"constant_velocity", "sinusoid", "hold", "min_jerk"};
    std::fprintf(f, "%zu,%s,%s,%s,%s,%s,%s,%s,%.17g,%s", r.item, r.collision ? "collision" : "free",
                 spec.arms[static_cast<std::size_t>(r.arm)].name.c_str(),
                 spec.model_errors[static_cast<std::size_t>(r.model_error)].name.c_str(),
                 spec.motions[static_cast<std::size_t>(r.motion)].name.c_str(),
                 kKinds[static_cast<int>(spec.motions[static_cast<std::size_t>(r.motion)].kind)],
                 spec.sensors[static_cast<std::size_t>(r.sensor)].name.c_str(),
                 spec.detectors[static_cast<std::size_t>(r.detector)].name.c_str(),
                 spec.threshold_scales[static_cast<std::size_t>(r.scale)],
                 r.collision ? SweepProfileName(r.profile) : "none");
    link(r.link, r.collision);
    std::fprintf(f, ",%d,%llu", r.draw, static_cast<unsigned long long>(r.seed));
    opt(r.magnitude, r.collision);
    num(r.point_fraction, r.collision);
    const bool contact = r.profile == SweepProfile::kObstacle || r.profile == SweepProfile::kClamp;
    num(r.direction_deg, r.collision && !contact);
    opt(r.onset, r.collision);
    std::fprintf(f, ",%d", r.detected ? 1 : 0);
    opt(r.delay, r.detected);
    link(r.latch_link, r.detected);
    link(r.isolated_link, r.detected);
    std::fprintf(f, ",%d", r.false_alarms);
    num(r.exposure, true);
    opt(r.force_error_latch, r.detected);
    opt(r.force_error_settled, r.detected);
    opt(r.force_at_latch, r.detected);
    opt(r.armed_fraction, true);
    if (spatial) {
      num(r.azimuth_deg, r.collision && !contact && !spec.arms[static_cast<std::size_t>(r.arm)].arm.is_planar());
    }
    if (!spec.target_rates_per_hour.empty()) num(spec.target_rates_per_hour[static_cast<std::size_t>(r.target)], true);
    for (const std::vector<std::optional<double>>* v : {&r.limit, &r.bound}) {
      for (const std::optional<double>& l : *v) opt(l, r.collision);
      if (v->empty()) {
        for (std::size_t i = 0; i < spec.limit_rates_per_hour.size(); ++i) num(0, false);
      }
    }
    num(r.simulated, true);
    std::fprintf(f, "\n");
  }
  const bool formatted = std::fclose(f) == 0;
  const std::string text = formatted ? std::string(buffer, size) : std::string();
  std::free(buffer);
  if (!formatted) throw std::runtime_error("cannot format " + path + ": out of memory");
  WriteFileAtomically(path, text, tool);
}

}  // namespace cdi::sweep
