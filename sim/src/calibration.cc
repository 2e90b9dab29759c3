#include "cdi/sim/calibration.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include "cdi/model/arm_dynamics.h"
#include "cdi/model/arm_parameters.h"
#include "cdi/model/chain_motions.h"
#include "cdi/model/chain_parameters.h"

namespace cdi::sim {

using model::Arm;
using model::ChainData;
using model::ChainModel;
using model::ChainParameterProblem;
using model::ChainParameters;
using model::ChainParameterScales;
using model::DynamicParameters;
using model::DynamicParameterScales;
using model::JointVector;
using model::kChainParametersPerLink;
using model::kInertialParametersPerLink;
using model::kParametersPerLink;
using model::MeasuredState;
using model::RandomMinimumJerkMove;
using model::RandomSinusoid;
using model::ReachOptions;
using model::Trajectory;
using model::WithChainParameters;
using model::WithDynamicParameters;
using observer::BandMode;
using observer::MomentumObserver;
using observer::ObserverConfig;
using observer::ObserverGains;
using observer::ObserverKind;
using observer::ResidualDetector;
using observer::Threshold;
using plant::SensorProfile;

void RequireCalibratableSensor(const SensorProfile& sensor, const std::string& where) {
  const int counts = sensor.encoder_counts_per_rev;
  if (counts > 0 && counts < kMinCalibrationEncoderCounts) {
    std::ostringstream step;
    step << 2.0 * M_PI / counts;
    throw std::invalid_argument(where + ": key 'encoder_counts_per_rev': value '" + std::to_string(counts) +
                                "' (a step of " + step.str() + " rad): expected 0 (no quantization) or at least " +
                                std::to_string(kMinCalibrationEncoderCounts) +
                                " counts per revolution to calibrate a threshold");
  }
}
namespace {

struct Run {
  double speed;
  std::string label;        // what it is, for messages
  std::size_t samples = 0;  // before the settle too
  std::size_t armed = 0;    // after the settle, with every band scale finite
  std::vector<double> t;
  std::vector<JointVector> r, qd, scale;
  std::vector<double> g;  // joint tests: the statistic
};

// Least-squares slope through (x, y) with intercept; slope clamped at ≥ 0.
double Slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  const double den = n * sxx - sx * sx;
  return den > 0 ? std::max(0.0, (n * sxy - sx * sy) / den) : 0.0;
}

// One collision-free calibration run of `motion` with noise seed `seed`.
ClosedLoopSetup MotionSetup(const ClosedLoopSetup& base, const Trajectory& motion, std::uint64_t seed,
                            const CalibrationSpec& spec) {
  ClosedLoopSetup s = base;
  s.scenario = FreeMotion(base.arm.num_joints(), 0.0, spec.duration);
  s.scenario.trajectory = motion;
  s.seed = seed;
  s.duration = spec.duration;
  s.thresholds.clear();
  s.react = false;
  return s;
}

// One collision-free sample sequence and the constant speed it was run at
// (−1: a reversal motion or a recording, to which no r0 table applies).
struct Recording {
  double speed;
  std::vector<MeasuredState> x;
  std::vector<MeasuredState> reference;  // the commanded motion at the same instants (empty: unknown)
  std::string label;                     // what it is, for messages
};

// The reference trajectory at the recording's instants, as samples (motor
// angles = link angles, no torque: the identification's regressor needs
// neither).
std::vector<MeasuredState> ReferenceSamples(const Trajectory& motion, const std::vector<MeasuredState>& rec) {
  std::vector<MeasuredState> out = rec;
  JointVector qdd;
  for (MeasuredState& x : out) {
    motion.Evaluate(x.time, &x.q, &x.qd, &qdd);
    x.theta = x.q;
    x.thetad = x.qd;
    x.tau_motor.setZero();
    x.tau_elastic.setZero();
  }
  return out;
}

// Simulates the calibration motions once each per seed, recording what the
// detectors see: the constant speeds, then the reversal motions.
std::vector<Recording> SimulateCalibration(const ClosedLoopSetup& base, const CalibrationSpec& spec) {
  const int n = base.arm.num_joints();
  std::vector<std::pair<double, Trajectory>> motions;
  for (double v : spec.speeds) motions.emplace_back(v, FreeMotion(n, v, spec.duration).trajectory);
  for (const Trajectory& m : spec.reversal_motions) motions.emplace_back(-1.0, m);
  std::vector<Recording> out;
  std::size_t reversal = 0;
  for (const auto& [speed, motion] : motions) {
    if (speed < 0.0) ++reversal;
    for (std::uint64_t seed : spec.seeds) {
      ClosedLoopSetup s = MotionSetup(base, motion, seed, spec);
      s.observers.clear();
      s.record_measured = true;
      std::vector<MeasuredState> x = RunClosedLoop(s).measured;
      std::vector<MeasuredState> reference = ReferenceSamples(motion, x);
      std::ostringstream label;
      if (speed >= 0.0) {
        label << "the run at " << speed << " rad/s, seed " << seed;
      } else {
        label << "reversal motion " << reversal << ", seed " << seed;
      }
      out.push_back({speed, std::move(x), std::move(reference), label.str()});
    }
  }
  return out;
}

std::vector<std::vector<MeasuredState>> Samples(const std::vector<Recording>& recs) {
  std::vector<std::vector<MeasuredState>> out;
  for (const Recording& r : recs) out.push_back(r.x);
  return out;
}

// The references, if every recording has one (else empty).
std::vector<std::vector<MeasuredState>> References(const std::vector<Recording>& recs) {
  std::vector<std::vector<MeasuredState>> out;
  for (const Recording& r : recs) {
    if (r.reference.empty()) return {};
    out.push_back(r.reference);
  }
  return out;
}

// Every observer run over each recording, as cdi-observer would (in a closed
// loop without reaction the detectors do not act on the loop, so this equals
// running them in it). runs[i] are observer i's runs.
std::vector<std::vector<Run>> DetectorRuns(const Arm& arm, const std::vector<ObserverConfig>& observers,
                                           const std::vector<Recording>& recordings, double period,
                                           const CalibrationSpec& spec) {
  std::vector<std::vector<Run>> runs(observers.size());
  for (std::size_t i = 0; i < observers.size(); ++i) {
    for (const Recording& rec : recordings) {
      if (rec.x.empty()) continue;
      ResidualDetector det(observers[i], arm, period);
      Run run{rec.speed, rec.label, rec.x.size(), 0, {}, {}, {}, {}, {}};
      for (const MeasuredState& x : rec.x) {
        const JointVector& r = det.Update(x);
        if (x.time - rec.x.front().time < spec.settle) continue;
        run.t.push_back(x.time);
        run.r.push_back(r);
        run.qd.push_back(x.qd);
        run.g.push_back(det.statistic());
        run.scale.push_back(det.band_scale());
        if (det.band_scale().allFinite()) ++run.armed;
      }
      runs[i].push_back(std::move(run));
    }
  }
  return runs;
}

// Per observer, the fraction of its samples after the settle on which it was
// armed; throws DetectorNotArmed below kMinArmedFraction (calibration.h).
std::vector<double> RequireArmed(const std::vector<ObserverConfig>& observers,
                                 const std::vector<std::vector<Run>>& runs) {
  std::vector<double> fractions;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    std::size_t armed = 0, total = 0;
    for (const Run& run : runs[i]) {
      armed += run.armed;
      total += run.t.size();
    }
    const double fraction = total > 0 ? static_cast<double>(armed) / static_cast<double>(total) : 0.0;
    if (total > 0 && fraction < kMinArmedFraction) {
      std::ostringstream m;
      m << "detector '" << observers[i].name << "' was armed on " << 100.0 * fraction << " % of the " << total
        << " samples after the settle: expected at least " << 100.0 * kMinArmedFraction
        << " % (a GLR restarts its windows after an interval longer than its max_gap; see "
           "docs/guides/recording.md); nothing written";
      throw DetectorNotArmed(m.str());
    }
    fractions.push_back(fraction);
  }
  return fractions;
}

Threshold Fit(const std::vector<Run>& runs, int n, const CalibrationSpec& spec);
// A joint test (the GLR): its estimate has no model-error offset to remove
// (the window's quadratic baseline takes it), so r0 = 0 and the limit on g is
// the largest g of the runs × (1 + margin) (margin_abs, in N·m, does not apply).
Threshold FitJointTest(const std::vector<Run>& runs, int n, const CalibrationSpec& spec) {
  Threshold th;
  th.active_after = spec.settle;
  th.r0 = th.k4 = th.k5 = JointVector::Zero(n);
  double g = 0.0;
  std::size_t count = 0;
  for (const Run& run : runs) {
    for (double v : run.g) g = std::max(g, v);
    count += run.g.size();
  }
  if (count == 0) {
    throw std::invalid_argument("calibration: no sample after the settle time (" + std::to_string(spec.settle) +
                                " s) in any run: expected runs longer than --settle");
  }
  th.joint_limit = g * (1.0 + spec.margin);
  return th;
}

// Scales th to the target false-alarm rate (see CalibrationSpec).
void ApplyTargetRate(const std::vector<Run>& runs, bool joint, const CalibrationSpec& spec, Threshold* th) {
  std::vector<double> maxima;
  JointVector lo, hi;
  for (const Run& run : runs) {
    double block_end = -1.0, m = 0.0;
    for (std::size_t k = 0; k < run.t.size(); ++k) {
      if (block_end < 0.0) block_end = run.t[k] + spec.block;
      double u = 0.0;
      if (joint) {
        u = run.g[k];
      } else {
        th->Band(run.t[k], run.qd[k], &lo, &hi);
        for (Eigen::Index j = 0; j < lo.size(); ++j) {
          const double half = 0.5 * (hi[j] - lo[j]);
          if (half > 0.0) u = std::max(u, std::abs(run.r[k][j] - 0.5 * (hi[j] + lo[j])) / half);
        }
      }
      m = std::max(m, u);
      if (run.t[k] >= block_end - 1e-9) {
        maxima.push_back(m);
        m = 0.0;
        block_end = -1.0;
      }
    }
  }
  if (maxima.size() < 2) {
    double longest = 0.0;
    for (const Run& run : runs) longest = std::max(longest, run.t.empty() ? 0.0 : run.t.back() - run.t.front());
    std::ostringstream m;
    m << "calibration: the target rate's Gumbel fit needs at least 2 block maxima of " << spec.block
      << " s after the settle; the runs give " << maxima.size() << " (the longest holds " << longest
      << " s after a settle of " << spec.settle
      << " s): expected runs of at least settle + block = " << spec.settle + spec.block << " s";
    throw std::invalid_argument(m.str());
  }
  const double level = GumbelLevel(maxima, spec.target_rate_per_hour * spec.block / 3600.0);
  if (joint) {
    th->joint_limit = level;
  } else {
    th->k4 *= level;
    th->k5 *= level;
  }
}

// The GLR's samples for one full window: its baseline and longest window.
std::size_t GlrWindowSamples(const ObserverConfig& o) {
  return static_cast<std::size_t>(o.glr.baseline + (o.glr.windows.empty() ? 0 : o.glr.windows.back()));
}

// A joint test whose windows fit none of the runs is refused: its limit would
// be fitted on a statistic that never tested a full window.
void RequireGlrWindowFits(const ObserverConfig& o, const std::vector<Run>& runs) {
  const std::size_t need = GlrWindowSamples(o);
  std::size_t longest = 0;
  for (const Run& run : runs) longest = std::max(longest, run.samples);
  if (!runs.empty() && longest < need) {
    const std::size_t baseline = static_cast<std::size_t>(o.glr.baseline);
    throw std::invalid_argument("calibration: detector '" + o.name + "': baseline " + std::to_string(baseline) +
                                " + longest window " + std::to_string(need - baseline) + " = " + std::to_string(need) +
                                " samples, and the longest run holds " + std::to_string(longest) +
                                ": expected runs of at least " + std::to_string(need) +
                                " samples (the statistic never tested a full window)");
  }
}

// What the data check finds for one detector's fitted threshold (see
// kOutlierFactor in calibration.h), appended to `out`.
void DataWarnings(const ObserverConfig& o, const std::vector<Run>& runs, const Threshold& th,
                  const CalibrationSpec& spec, double period, std::vector<std::string>* out) {
  const bool joint = o.gains.kind == ObserverKind::kMomentumGlr;
  const std::string who = "detector '" + o.name + "': ";
  if (joint) {
    const std::size_t need = GlrWindowSamples(o);
    for (const Run& run : runs) {
      if (run.samples < need) {
        out->push_back(who + run.label + " holds " + std::to_string(run.samples) +
                       " samples, fewer than its baseline and longest window (" + std::to_string(need) +
                       "): it never tested a full window");
      }
    }
    if (spec.settle < static_cast<double>(need) * period - 1e-12) {
      std::ostringstream m;
      m << who << "the settle (" << spec.settle << " s) is shorter than its baseline and longest window ("
        << static_cast<double>(need) * period << " s): its limit is fitted on partly filled windows too";
      out->push_back(m.str());
    }
  }
  if (spec.target_rate_per_hour > 0.0) {
    for (const Run& run : runs) {
      const double length = run.t.empty() ? 0.0 : run.t.back() - run.t.front() + period;
      if (length < spec.block) {
        std::ostringstream m;
        m << who << run.label << " holds " << length << " s after the settle, less than one Gumbel block ("
          << spec.block << " s): it gives the target rate's fit no maximum";
        out->push_back(m.str());
      }
    }
  }
  // Outlier windows: per window the peak of the normalized statistic, per
  // joint for a band detector (each joint's band is set by its own largest
  // excursion), the joint statistic for the GLR.
  struct Window {
    const Run* run;
    double start;
    std::vector<double> peak;  // per channel
  };
  const std::size_t channels = joint ? 1 : static_cast<std::size_t>(th.k5.size());
  std::vector<Window> windows;
  JointVector lo, hi;
  for (const Run& run : runs) {
    Window w{&run, -1.0, std::vector<double>(channels, 0.0)};
    for (std::size_t k = 0; k < run.t.size(); ++k) {
      if (w.start < 0.0) w.start = run.t[k];
      if (joint) {
        const double u = th.joint_limit > 0.0 ? run.g[k] / th.joint_limit : 0.0;
        if (std::isfinite(u)) w.peak[0] = std::max(w.peak[0], u);
      } else {
        th.Band(run.t[k], run.qd[k], &lo, &hi);
        for (Eigen::Index j = 0; j < lo.size(); ++j) {
          const double half = 0.5 * (hi[j] - lo[j]);
          const double u = half > 0.0 ? std::abs(run.r[k][j] - 0.5 * (hi[j] + lo[j])) / half : 0.0;
          if (std::isfinite(u)) w.peak[static_cast<std::size_t>(j)] = std::max(w.peak[static_cast<std::size_t>(j)], u);
        }
      }
      if (run.t[k] >= w.start + spec.block - 1e-9) {
        windows.push_back(w);
        w = Window{&run, -1.0, std::vector<double>(channels, 0.0)};
      }
    }
  }
  if (windows.size() < kOutlierMinWindows) return;
  for (std::size_t c = 0; c < channels; ++c) {
    std::vector<double> peaks;
    for (const Window& w : windows) peaks.push_back(w.peak[c]);
    std::nth_element(peaks.begin(), peaks.begin() + static_cast<std::ptrdiff_t>(peaks.size() / 2), peaks.end());
    const double median = peaks[peaks.size() / 2];
    if (!(median > 0.0)) continue;
    std::vector<const Window*> outliers;
    for (const Window& w : windows) {
      if (w.peak[c] > kOutlierFactor * median && w.peak[c] > kOutlierMinPeak) outliers.push_back(&w);
    }
    std::sort(outliers.begin(), outliers.end(),
              [c](const Window* a, const Window* b) { return a->peak[c] > b->peak[c]; });
    const std::string what = joint ? "its statistic" : "joint " + std::to_string(c + 1);
    for (std::size_t i = 0; i < std::min<std::size_t>(outliers.size(), 3); ++i) {
      const Window& w = *outliers[i];
      std::ostringstream m;
      m.precision(3);
      m << who << what << ": outlier window: " << w.run->label << ", " << w.start << " to " << w.start + spec.block
        << " s, peaks at " << w.peak[c] / median << " times the median window's peak (" << w.peak[c] << " against "
        << median << " of the threshold, over " << windows.size() << " windows of " << spec.block
        << " s; an outlier is above " << kOutlierFactor << " times and " << kOutlierMinPeak
        << " of the threshold): a contact, a glitch or a jump in the data there sets the threshold";
      out->push_back(m.str());
    }
    if (outliers.size() > 3) {
      out->push_back(who + what + ": " + std::to_string(outliers.size() - 3) + " more outlier windows");
    }
  }
}

}  // namespace

double ChiSquareLevel(int dof, double p) {
  if (dof < 1 || !(p > 0.0 && p < 1.0)) throw std::invalid_argument("ChiSquareLevel: expected dof >= 1 and 0 < p < 1");
  // Survival Q(x): exact for even dof, Q = e^{−x/2} Σ_{k<dof/2} (x/2)^k / k!;
  // odd dof by Wilson–Hilferty (χ²/dof)^{1/3} ≈ normal (within a few % of x
  // at these tails).
  auto survival = [dof](double x) {
    if (dof % 2 == 0) {
      double term = 1.0, sum = 1.0;
      for (int k = 1; k < dof / 2; ++k) {
        term *= 0.5 * x / k;
        sum += term;
      }
      return std::exp(-0.5 * x) * sum;
    }
    const double d = dof, z = (std::cbrt(x / d) - (1.0 - 2.0 / (9.0 * d))) / std::sqrt(2.0 / (9.0 * d));
    return 0.5 * std::erfc(z / std::sqrt(2.0));
  };
  double lo = 0.0, hi = 1.0;
  while (survival(hi) > p) hi *= 2.0;
  for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (survival(mid) > p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double GumbelLevel(const std::vector<double>& x, double p) {
  if (x.size() < 2 || !(p > 0.0 && p < 1.0)) {
    throw std::invalid_argument("GumbelLevel: expected >= 2 block maxima and 0 < p < 1");
  }
  double mean = 0.0, var = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  for (double v : x) var += (v - mean) * (v - mean);
  var /= static_cast<double>(x.size() - 1);
  const double beta = std::sqrt(6.0 * var) / M_PI;
  const double mu = mean - 0.5772156649015329 * beta;
  return mu - beta * std::log(-std::log1p(-p));
}

namespace {
// The recording with every velocity replaced by the central difference of
// the angles over ±m samples, (q_{k+m} − q_{k−m}) / (t_{k+m} − t_{k−m})
// (narrower at the ends): no lag, encoder noise and quantization averaged
// over 2m samples instead of differenced over one (offline, so the future
// samples are there).
std::vector<MeasuredState> SmoothedVelocities(const std::vector<MeasuredState>& rec, int m) {
  std::vector<MeasuredState> out = rec;
  if (m < 1) return out;
  const std::size_t n = rec.size();
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t w = std::min({static_cast<std::size_t>(m), k, n - 1 - k});
    if (w == 0) continue;
    const MeasuredState &a = rec[k - w], &b = rec[k + w];
    const double span = b.time - a.time;
    out[k].qd = (b.q - a.q) / span;
    out[k].thetad = (b.theta - a.theta) / span;
  }
  return out;
}
// The parameter vector identification fits for `model` (the detector's
// prior model of the arm): a planar arm's π (arm_parameters.h), any other
// chain's (chain_parameters.h).
struct Parametrization {
  Arm prior;
  Eigen::VectorXd p0, scale;
  int per_link = 0;
  explicit Parametrization(const Arm& model) : prior(model) {
    if (model.planar) {
      p0 = DynamicParameters(*model.planar);
      scale = DynamicParameterScales(*model.planar);
      per_link = kParametersPerLink;
    } else {
      p0 = ChainParameters(model.chain);
      scale = ChainParameterScales(model.chain);
      per_link = kChainParametersPerLink;
    }
  }
  // The model with parameters p.
  Arm At(const Eigen::VectorXd& p) const {
    if (prior.planar) return WithDynamicParameters(*prior.planar, p);
    return Arm(WithChainParameters(prior.chain, p));
  }
  // What makes p inconsistent ("" if nothing; a planar π only needs masses > 0).
  std::string Problem(const Eigen::VectorXd& p) const {
    if (!prior.planar) return ChainParameterProblem(prior.chain, p);
    for (int i = 0; i < prior.num_joints(); ++i) {
      if (!(p[kParametersPerLink * i] > 0.0)) {
        return "link " + std::to_string(i + 1) + " mass fitted as " + std::to_string(p[kParametersPerLink * i]) +
               " kg; expected > 0";
      }
    }
    return "";
  }
};

}  // namespace

std::vector<Trajectory> ReachableCalibrationMoves(const Arm& arm, int count, std::uint64_t seed,
                                                  double speed_fraction) {
  if (arm.is_planar()) {
    throw std::invalid_argument("ReachableCalibrationMoves: " + arm.name() +
                                " is a planar arm (its calibration runs at constant speeds)");
  }
  const ChainModel model(arm.chain);
  ChainData data(model);
  std::vector<Trajectory> moves;
  for (int i = 0; i < count; ++i) {
    std::mt19937_64 rng(seed + static_cast<std::uint64_t>(i));
    moves.push_back(RandomMinimumJerkMove(model, data, rng, ReachOptions{}, speed_fraction, 1.0, 0.25));
  }
  return moves;
}

std::vector<Trajectory> ReachableCalibrationSinusoids(const Arm& arm, const CalibrationSinusoids& spec) {
  if (arm.is_planar()) {
    throw std::invalid_argument("ReachableCalibrationSinusoids: " + arm.name() +
                                " is a planar arm (its calibration sinusoids are written out)");
  }
  const ChainModel model(arm.chain);
  ChainData data(model);
  std::vector<Trajectory> sinusoids;
  for (int i = 0; i < spec.count; ++i) {
    std::mt19937_64 rng(spec.seed + static_cast<std::uint64_t>(i));
    sinusoids.push_back(RandomSinusoid(model, data, rng, ReachOptions{}, spec.amplitude_fraction, spec.min_frequency,
                                       spec.max_frequency, spec.speed_fraction));
  }
  return sinusoids;
}

Eigen::VectorXd IdentifyDynamicParameters(const Arm& arm, const ObserverConfig& detector,
                                          const std::vector<std::vector<MeasuredState>>& recordings,
                                          const std::vector<std::vector<MeasuredState>>& references, double period,
                                          const CalibrationSpec& spec) {
  if (!spec.identify_model) return Eigen::VectorXd();
  if (references.size() != recordings.size()) {
    throw std::invalid_argument(
        "IdentifyDynamicParameters: expected one reference (the commanded motion) per recording");
  }
  ObserverConfig prior = detector;
  prior.identified_parameters.resize(0);
  const Parametrization space(prior.Model(arm));
  const Arm& model = space.prior;
  const Eigen::VectorXd &p0 = space.p0, &scale = space.scale;
  const Eigen::Index np = p0.size();
  const int n = arm.num_joints();
  ObserverGains gains;
  gains.kind = ObserverKind::kFirstOrder;
  gains.k1 = JointVector::Constant(n, spec.identification_gain);
  gains.k2 = gains.k3 = JointVector::Zero(n);
  // h: the perturbation, in units of each entry's scale. The residual is
  // linear in π, so h only sets the rounding (1e-2: O(1e-14) relative). A
  // chain's π + h e_i must stay physically consistent to make a model: where
  // it does not (a link on the triangle inequality's boundary), −h is taken.
  constexpr double h = 1e-2;
  MomentumObserver residual(model, gains, true, period);
  std::vector<MomentumObserver> columns;  // π̂ and π̂ + step_i e_i, on the regressor's samples
  std::vector<double> steps(static_cast<std::size_t>(np), h);
  columns.emplace_back(model, gains, true, period);
  for (Eigen::Index i = 0; i < np; ++i) {
    Eigen::VectorXd p = p0;
    p[i] += h * scale[i];
    if (!space.Problem(p).empty()) {
      p[i] = p0[i] - h * scale[i];
      steps[static_cast<std::size_t>(i)] = -h;
    }
    columns.emplace_back(space.At(p), gains, true, period);
  }
  Eigen::MatrixXd ata = Eigen::MatrixXd::Zero(np, np);
  Eigen::VectorXd atb = Eigen::VectorXd::Zero(np);
  Eigen::MatrixXd phi(n, np);
  std::size_t used = 0;
  for (std::size_t j = 0; j < recordings.size(); ++j) {
    const std::vector<MeasuredState> rec = SmoothedVelocities(recordings[j], spec.identification_smoothing);
    const std::vector<MeasuredState>& reg = references[j];
    if (rec.empty()) continue;
    if (reg.size() != rec.size()) throw std::invalid_argument("IdentifyDynamicParameters: reference length");
    residual.Reset(rec.front());
    for (MomentumObserver& o : columns) o.Reset(reg.front());
    for (std::size_t k = 1; k < rec.size(); ++k) {
      const JointVector& r = residual.Update(rec[k]);
      const JointVector c0 = columns[0].Update(reg[k]);
      for (Eigen::Index i = 0; i < np; ++i) {
        phi.col(i) =
            (c0 - columns[static_cast<std::size_t>(i + 1)].Update(reg[k])) / steps[static_cast<std::size_t>(i)];
      }
      if (rec[k].time - rec.front().time < spec.settle) continue;
      ata.noalias() += phi.transpose() * phi;
      atb.noalias() += phi.transpose() * r;
      ++used;
    }
  }
  if (used == 0) throw std::runtime_error("IdentifyDynamicParameters: no sample after the settle time");
  // Columns normalized to unit norm (Jacobi), then a ridge of
  // `identification_ridge` on that unit scale: a combination of parameters
  // whose columns cancel (one the motions do not excite, however large each
  // column is) has eigenvalue ≪ 1 and is damped by λ/(λ + ridge); an
  // independent column, however small, has eigenvalue ≈ 1 and is fitted. A
  // parameter absent from the dynamics (the first link's mass) stays put.
  const double largest = ata.diagonal().maxCoeff();
  Eigen::VectorXd d(np);
  for (Eigen::Index i = 0; i < np; ++i) d[i] = ata(i, i) > 1e-18 * largest ? 1.0 / std::sqrt(ata(i, i)) : 0.0;
  const Eigen::MatrixXd normalized = d.asDiagonal() * ata * d.asDiagonal();
  const Eigen::VectorXd y =
      (normalized + spec.identification_ridge * Eigen::MatrixXd::Identity(np, np)).ldlt().solve(d.asDiagonal() * atb);
  const Eigen::VectorXd delta = d.asDiagonal() * y;
  Eigen::VectorXd p = p0 + scale.cwiseProduct(delta);
  if (!p.allFinite()) throw std::runtime_error("IdentifyDynamicParameters: the fit is not finite");
  if (arm.planar) {
    const std::string problem = space.Problem(p);
    if (!problem.empty()) {
      throw std::runtime_error("IdentifyDynamicParameters: " + problem +
                               " (do the calibration motions move that link?)");
    }
    return p;
  }
  // A chain has 12 standard parameters per link, many of them excited only
  // in combinations that the noise of a few moves already blurs: besides
  // the ridge, each entry is drawn to the prior in its own scale,
  // μ |δ|² with μ = identification_prior_weight × the mean diagonal of the
  // scaled normal equations (an entry whose column is that much weaker than
  // the average moves little; a well-excited one is fitted).
  const double mean_diagonal = ata.diagonal().sum() / static_cast<double>(np);
  const Eigen::MatrixXd lhs =
      normalized + spec.identification_ridge * Eigen::MatrixXd::Identity(np, np) +
      Eigen::MatrixXd((spec.identification_prior_weight * mean_diagonal * d.cwiseAbs2()).asDiagonal());
  const Eigen::VectorXd rhs = d.asDiagonal() * atb;
  Eigen::VectorXd yh = lhs.ldlt().solve(rhs);
  p = p0 + scale.cwiseProduct(d.asDiagonal() * yh);
  // Then a link whose inertial parameters still leave the physically
  // consistent set (an inertia about the COM that is not positive definite,
  // or moments that violate the triangle inequality) is pulled back along
  // the segment to its prior (consistent; the set is convex, the
  // pseudo-inertia being linear in π) to 95 % of the way to the boundary and
  // held there; a negative friction is held at zero; the free entries are
  // refitted with the held ones fixed, until every link is consistent (each
  // round holds at least one more entry).
  const int per = space.per_link;
  std::vector<bool> held(static_cast<std::size_t>(np), false);
  for (int round = 0; round <= 2 * n; ++round) {
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      const Eigen::Index b = per * i;
      // Friction below zero: held at zero.
      for (Eigen::Index k = b + kInertialParametersPerLink; k < b + per; ++k) {
        if (p[k] < 0.0 && !held[static_cast<std::size_t>(k)] && d[k] > 0.0) {
          yh[k] = -p0[k] / (scale[k] * d[k]);
          held[static_cast<std::size_t>(k)] = true;
          changed = true;
        }
      }
      // Inertial parameters outside the set: pulled back toward the prior.
      if (held[static_cast<std::size_t>(b)]) continue;
      Eigen::VectorXd only = p0;
      only.segment(b, kInertialParametersPerLink) = p.segment(b, kInertialParametersPerLink);
      if (space.Problem(only).empty()) continue;
      double lo = 0.0, hi = 1.0;  // consistent at lo, not at hi
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        only.segment(b, kInertialParametersPerLink) =
            p0.segment(b, kInertialParametersPerLink) + mid * (p - p0).segment(b, kInertialParametersPerLink);
        (space.Problem(only).empty() ? lo : hi) = mid;
      }
      yh.segment(b, kInertialParametersPerLink) *= 0.95 * lo;
      for (Eigen::Index k = b; k < b + kInertialParametersPerLink; ++k) held[static_cast<std::size_t>(k)] = true;
      changed = true;
    }
    if (!changed) break;
    // Refit the free entries with the held ones fixed.
    std::vector<Eigen::Index> free;
    for (Eigen::Index k = 0; k < np; ++k) {
      if (!held[static_cast<std::size_t>(k)]) free.push_back(k);
    }
    if (!free.empty()) {
      const auto nf = static_cast<Eigen::Index>(free.size());
      Eigen::MatrixXd a_ff(nf, nf);
      Eigen::VectorXd b_f(nf);
      for (Eigen::Index r = 0; r < nf; ++r) {
        const Eigen::Index fr = free[static_cast<std::size_t>(r)];
        b_f[r] = rhs[fr];
        for (Eigen::Index k = 0; k < np; ++k) {
          if (held[static_cast<std::size_t>(k)]) b_f[r] -= lhs(fr, k) * yh[k];
        }
        for (Eigen::Index c = 0; c < nf; ++c) a_ff(r, c) = lhs(fr, free[static_cast<std::size_t>(c)]);
      }
      const Eigen::VectorXd y_f = a_ff.ldlt().solve(b_f);
      for (Eigen::Index r = 0; r < nf; ++r) yh[free[static_cast<std::size_t>(r)]] = y_f[r];
    }
    p = p0 + scale.cwiseProduct(d.asDiagonal() * yh);
  }
  const std::string problem = space.Problem(p);
  if (!p.allFinite() || !problem.empty()) {
    throw std::runtime_error("IdentifyDynamicParameters: the fit is not physically consistent: " + problem);
  }
  return p;
}

JointVector ResidualTorqueRms(const Arm& arm, const ObserverConfig& detector,
                              const std::vector<std::vector<MeasuredState>>& recordings, double period,
                              const CalibrationSpec& spec) {
  const Arm model = detector.Model(arm);
  const int n = arm.num_joints();
  ObserverGains gains;
  gains.kind = ObserverKind::kFirstOrder;
  gains.k1 = JointVector::Constant(n, spec.identification_gain);
  gains.k2 = gains.k3 = JointVector::Zero(n);
  MomentumObserver residual(model, gains, true, period);
  // r starts at 0 and reaches the model's torque error within a few 1/K.
  const double skip = 5.0 / spec.identification_gain;
  JointVector sum = JointVector::Zero(n);
  std::size_t used = 0;
  for (const std::vector<MeasuredState>& raw : recordings) {
    if (raw.empty()) continue;
    const std::vector<MeasuredState> rec = SmoothedVelocities(raw, spec.identification_smoothing);
    residual.Reset(rec.front());
    for (std::size_t k = 1; k < rec.size(); ++k) {
      const JointVector& r = residual.Update(rec[k]);
      if (rec[k].time - rec.front().time < skip) continue;
      sum += r.cwiseAbs2();
      ++used;
    }
  }
  if (used == 0) {
    throw std::invalid_argument("ResidualTorqueRms: no sample after the first " + std::to_string(skip) +
                                " s (5 / identification_gain) of each recording: expected longer recordings");
  }
  return (sum / static_cast<double>(used)).cwiseSqrt();
}

bool RecordingIdentification::Improves() const {
  return parameters.size() > 0 && rms_after.squaredNorm() < rms_before.squaredNorm();
}

RecordingIdentification IdentifyFromRecordings(const Arm& arm, const ObserverConfig& detector,
                                               const std::vector<std::vector<MeasuredState>>& recordings, double period,
                                               const CalibrationSpec& spec) {
  const double f = spec.identification_held_out;
  if (!(f > 0.0 && f < 1.0)) {
    throw std::invalid_argument("IdentifyFromRecordings: identification_held_out " + std::to_string(f) +
                                ": expected a fraction in (0, 1)");
  }
  // Per recording, the first part fits, the rest is held out; the regressor
  // is the fitting part itself, its velocities the smoothed differences.
  std::vector<std::vector<MeasuredState>> fit, held;
  for (const std::vector<MeasuredState>& rec : recordings) {
    if (rec.size() < 2) continue;
    const auto cut = static_cast<std::ptrdiff_t>(std::llround((1.0 - f) * static_cast<double>(rec.size())));
    fit.emplace_back(rec.begin(), rec.begin() + cut);
    held.emplace_back(rec.begin() + cut, rec.end());
  }
  if (fit.empty()) throw std::invalid_argument("IdentifyFromRecordings: no recording of two samples or more");
  std::vector<std::vector<MeasuredState>> regressor;
  for (const std::vector<MeasuredState>& rec : fit) {
    regressor.push_back(SmoothedVelocities(rec, spec.identification_smoothing));
  }
  ObserverConfig prior = detector;
  prior.identified_parameters.resize(0);
  RecordingIdentification out;
  out.parameters = IdentifyDynamicParameters(arm, prior, fit, regressor, period, spec);
  for (const auto& r : fit) out.fit_samples += r.size();
  for (const auto& r : held) out.held_out_samples += r.size();
  out.rms_before = ResidualTorqueRms(arm, prior, held, period, spec);
  out.rms_after = ResidualTorqueRms(arm, prior.Identified(out.parameters), held, period, spec);
  return out;
}

namespace {
// The null-law floor counted in episodes (NullFloor::kEpisodes): the
// fraction c of the χ² law's per-sample-and-window exceedances that start an
// episode of g, measured on the calibration runs at a reference level where
// that law puts p per sample and window: c = (upcrossings of the level) /
// (windows × p × samples), in (0, 1]. The reference is the highest of the
// levels p = 10⁻², 10^−2.5, …, 10⁻⁴ that the runs cross at least
// kMinUpcrossings times: c falls with the level (g's tail is lighter than its
// null law's, its excursions fewer and shorter than the law's further out),
// so it is measured as near the target's level as the runs resolve. c = 1
// when no level is crossed that often (g below its null law: ideal sensors).
constexpr double kMinUpcrossings = 10.0;
double EpisodeFraction(const std::vector<Run>& runs, int n, double windows) {
  double samples = 0.0;
  for (const Run& run : runs) samples += static_cast<double>(run.g.size());
  double fraction = 1.0;
  for (int half_decades = 4; half_decades <= 8 && samples > 0.0; ++half_decades) {
    const double p = std::pow(10.0, -0.5 * half_decades);
    const double level = ChiSquareLevel(n, p);
    double upcrossings = 0.0;
    for (const Run& run : runs) {
      bool above = false;
      for (double g : run.g) {
        if (g > level && !above) upcrossings += 1.0;
        above = g > level;
      }
    }
    if (upcrossings < kMinUpcrossings) break;
    fraction = std::min(1.0, upcrossings / (windows * p * samples));
  }
  return fraction;
}

// Fits each observer's threshold on its runs.
std::vector<Threshold> FitAll(const std::vector<ObserverConfig>& observers, int n,
                              const std::vector<std::vector<Run>>& all, const CalibrationSpec& spec) {
  std::vector<Threshold> out;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const bool joint = observers[i].gains.kind == ObserverKind::kMomentumGlr;
    if (joint) RequireGlrWindowFits(observers[i], all[i]);
    out.push_back(joint ? FitJointTest(all[i], n, spec) : Fit(all[i], n, spec));
    if (spec.target_rate_per_hour > 0.0) ApplyTargetRate(all[i], joint, spec, &out.back());
    if (joint && !all[i].empty() && all[i][0].t.size() > 1) {
      // Never below what the statistic's own null law (χ² with n dof per
      // window) exceeds at the target rate (1/h with the margin rule), per
      // sample and window: calibration runs that happen to be quieter than
      // the noise model (ideal sensors, or a lucky stretch) must not make a
      // threshold the model says fires more often.
      const double period = all[i][0].t[1] - all[i][0].t[0];
      const double rate = spec.target_rate_per_hour > 0.0 ? spec.target_rate_per_hour : 1.0;
      const observer::MomentumGlrConfig& glr = observers[i].glr;  // every window of every bank is one more test
      const double windows = static_cast<double>(
          std::max<std::size_t>(glr.windows.size() + glr.ramp_windows.size() + glr.still_windows.size(), 1));
      const double cluster = spec.null_floor == NullFloor::kEpisodes ? EpisodeFraction(all[i], n, windows) : 1.0;
      out.back().joint_limit =
          std::max(out.back().joint_limit, ChiSquareLevel(n, rate * period / 3600.0 / windows / cluster));
    }
  }
  return out;
}

// Identifies each observer's model (once per distinct prior model: detectors
// that share a model share its fit), fits the thresholds with the identified
// models for each target rate of `rates` (none: spec's own), and stores the
// model in each threshold. out[t][i]: rate t, observer i.
std::vector<std::vector<Threshold>> IdentifyAndFitAtRates(const Arm& arm, const std::vector<ObserverConfig>& observers,
                                                          const std::vector<Recording>& recordings, double period,
                                                          const CalibrationSpec& spec, const std::vector<double>& rates,
                                                          std::vector<std::string>* warnings = nullptr,
                                                          std::vector<double>* armed_fractions = nullptr) {
  const std::vector<std::vector<MeasuredState>> samples = Samples(recordings), references = References(recordings);
  // Without the commanded motion there is no unbiased regressor (the
  // measured one correlates with r through the closed loop): the detectors
  // keep their configured model.
  CalibrationSpec fit_spec = spec;
  if (references.empty()) fit_spec.identify_model = false;
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> fitted;  // prior π, identified π
  std::vector<ObserverConfig> identified;
  for (const ObserverConfig& c : observers) {
    ObserverConfig prior = c;
    prior.identified_parameters.resize(0);
    const Eigen::VectorXd p0 = fit_spec.identify_model ? Parametrization(prior.Model(arm)).p0 : Eigen::VectorXd();
    auto hit = std::find_if(fitted.begin(), fitted.end(), [&](const auto& f) { return f.first == p0; });
    if (hit == fitted.end()) {
      fitted.emplace_back(p0, IdentifyDynamicParameters(arm, prior, samples, references, period, fit_spec));
      hit = fitted.end() - 1;
    }
    identified.push_back(prior.Identified(hit->second));
  }
  const std::vector<std::vector<Run>> runs = DetectorRuns(arm, identified, recordings, period, spec);
  std::vector<std::vector<Threshold>> out;
  for (std::size_t t = 0; t < std::max<std::size_t>(rates.size(), 1); ++t) {
    CalibrationSpec at = spec;
    if (!rates.empty()) at.target_rate_per_hour = rates[t];
    out.push_back(FitAll(identified, arm.num_joints(), runs, at));
    if (t == 0) {  // after FitAll's checks of the windows against the runs, which say more
      const std::vector<double> fractions = RequireArmed(identified, runs);
      if (armed_fractions != nullptr) *armed_fractions = fractions;
    }
    for (std::size_t i = 0; i < out.back().size(); ++i) {
      out.back()[i].model_parameters = identified[i].identified_parameters;
      if (warnings != nullptr && t == 0) DataWarnings(identified[i], runs[i], out.back()[i], at, period, warnings);
    }
  }
  return out;
}

std::vector<Threshold> IdentifyAndFit(const Arm& arm, const std::vector<ObserverConfig>& observers,
                                      const std::vector<Recording>& recordings, double period,
                                      const CalibrationSpec& spec, std::vector<std::string>* warnings = nullptr,
                                      std::vector<double>* armed_fractions = nullptr) {
  return IdentifyAndFitAtRates(arm, observers, recordings, period, spec, {}, warnings, armed_fractions)[0];
}
}  // namespace

Threshold Calibrate(const ClosedLoopSetup& base, std::size_t index, const CalibrationSpec& spec,
                    std::vector<std::string>* warnings) {
  return IdentifyAndFit(base.arm, {base.observers.at(index)}, SimulateCalibration(base, spec),
                        base.plant.control_period, spec, warnings)[0];
}

std::vector<Threshold> CalibrateAll(const ClosedLoopSetup& base, const CalibrationSpec& spec) {
  return IdentifyAndFit(base.arm, base.observers, SimulateCalibration(base, spec), base.plant.control_period, spec);
}

std::vector<std::vector<Threshold>> CalibrateAllAtRates(const ClosedLoopSetup& base, const CalibrationSpec& spec,
                                                        const std::vector<double>& rates) {
  if (rates.empty()) throw std::invalid_argument("CalibrateAllAtRates: expected at least one target rate");
  for (double r : rates) {
    if (!(r > 0.0)) {
      throw std::invalid_argument("CalibrateAllAtRates: target rate " + std::to_string(r) + " per hour: expected > 0");
    }
  }
  return IdentifyAndFitAtRates(base.arm, base.observers, SimulateCalibration(base, spec), base.plant.control_period,
                               spec, rates);
}

std::vector<Threshold> CalibrateFromRecordings(const Arm& arm, const std::vector<ObserverConfig>& observers,
                                               const std::vector<std::vector<MeasuredState>>& recordings, double period,
                                               const CalibrationSpec& spec, std::vector<RecordingIdentification>* fits,
                                               std::vector<std::string>* warnings,
                                               std::vector<double>* armed_fractions) {
  if (recordings.empty()) throw std::invalid_argument("CalibrateFromRecordings: no recording");
  CalibrationSpec constant = spec;
  constant.table_speed = 0.0;  // a recording's motion has no known period: constant r0
  std::vector<Recording> recs;
  for (const std::vector<MeasuredState>& r : recordings) {
    recs.push_back({0.0, r, {}, "recording " + std::to_string(recs.size() + 1)});
  }
  if (fits != nullptr) fits->clear();
  if (!spec.identify_model) return IdentifyAndFit(arm, observers, recs, period, constant, warnings, armed_fractions);
  // Identified from the recordings themselves, once per distinct prior
  // model, and kept only if the held-out residual is lower.
  std::vector<std::pair<Eigen::VectorXd, RecordingIdentification>> fitted;
  std::vector<ObserverConfig> identified;
  for (const ObserverConfig& c : observers) {
    ObserverConfig prior = c;
    prior.identified_parameters.resize(0);
    const Eigen::VectorXd p0 = Parametrization(prior.Model(arm)).p0;
    auto hit = std::find_if(fitted.begin(), fitted.end(), [&](const auto& f) { return f.first == p0; });
    if (hit == fitted.end()) {
      fitted.emplace_back(p0, IdentifyFromRecordings(arm, prior, recordings, period, spec));
      hit = fitted.end() - 1;
    }
    const RecordingIdentification& fit = hit->second;
    if (fits != nullptr) fits->push_back(fit);
    if (!fit.Improves()) {
      std::ostringstream m;
      m.precision(4);
      m << "identification from the recordings refused for " << c.name
        << ": the held-out residual torque per joint (last " << spec.identification_held_out * 100.0
        << " % of each recording) is";
      for (Eigen::Index j = 0; j < fit.rms_before.size(); ++j) {
        m << (j ? "," : "") << " " << fit.rms_before[j] << " -> " << fit.rms_after[j];
      }
      m << " N·m rms (total " << fit.rms_before.norm() << " -> " << fit.rms_after.norm()
        << "): expected lower with the identified model (keep the configured model: identify_model false; "
           "cdi-calibrate: without --identify-recordings)";
      throw IdentificationRefused(m.str());
    }
    identified.push_back(prior.Identified(fit.parameters));
  }
  const std::vector<std::vector<Run>> runs = DetectorRuns(arm, identified, recs, period, constant);
  std::vector<Threshold> out = FitAll(identified, arm.num_joints(), runs, constant);
  const std::vector<double> fractions = RequireArmed(identified, runs);  // after FitAll's window checks
  if (armed_fractions != nullptr) *armed_fractions = fractions;
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i].model_parameters = identified[i].identified_parameters;
    if (warnings != nullptr) DataWarnings(identified[i], runs[i], out[i], constant, period, warnings);
  }
  return out;
}

namespace {

Threshold Fit(const std::vector<Run>& runs, int n, const CalibrationSpec& spec) {
  Threshold th;
  th.mode = spec.mode;
  th.active_after = spec.settle;
  th.r0 = JointVector::Zero(n);
  th.k4 = JointVector::Zero(n);
  th.k5 = JointVector::Zero(n);
  // r0: constant mean, or a table along the run at table_speed.
  std::size_t count = 0;
  for (const Run& run : runs) {
    for (const JointVector& r : run.r) th.r0 += r;
    count += run.r.size();
  }
  if (count == 0) {
    throw std::invalid_argument("calibration: no sample after the settle time (" + std::to_string(spec.settle) +
                                " s) in any run: expected runs longer than --settle");
  }
  th.r0 /= static_cast<double>(count);
  if (spec.table_speed > 0.0) {
    bool has_runs = false;
    std::string speeds;
    for (const Run& run : runs) {
      has_runs = has_runs || std::abs(run.speed - spec.table_speed) <= 1e-12;
      speeds += (speeds.empty() ? "" : " ") + std::to_string(run.speed);
    }
    if (!has_runs) {
      throw std::invalid_argument("--table-speed " + std::to_string(spec.table_speed) +
                                  ": no run at that speed (runs at " + speeds +
                                  " rad/s): expected one of the --speeds");
    }
    th.table_period = 2.0 * M_PI / spec.table_speed;
    const int cells = static_cast<int>(th.table_period / spec.table_step);
    std::vector<JointVector> sum(static_cast<std::size_t>(cells), JointVector::Zero(n));
    std::vector<int> hits(static_cast<std::size_t>(cells), 0);
    for (const Run& run : runs) {
      if (std::abs(run.speed - spec.table_speed) > 1e-12) continue;
      for (std::size_t k = 0; k < run.t.size(); ++k) {
        const double phase = std::fmod(run.t[k], th.table_period);
        const auto c = static_cast<std::size_t>(std::min(cells - 1, static_cast<int>(phase / spec.table_step)));
        sum[c] += run.r[k];
        ++hits[c];
      }
    }
    for (int c = 0; c < cells; ++c) {
      const auto i = static_cast<std::size_t>(c);
      if (hits[i] == 0) continue;
      th.table_time.push_back((c + 0.5) * spec.table_step);
      th.table_r0.push_back(sum[i] / hits[i]);
    }
  }
  // Only the runs the band is meant for: all speeds (constant r0) or the table's.
  auto applies = [&](const Run& run) {
    return spec.table_speed <= 0.0 || std::abs(run.speed - spec.table_speed) < 1e-12;
  };
  for (int j = 0; j < n; ++j) {
    std::vector<double> x, y;
    for (const Run& run : runs) {
      if (!applies(run)) continue;
      for (std::size_t k = 0; k < run.t.size(); ++k) {
        const double dev = run.r[k][j] - th.R0(run.t[k])[j];
        x.push_back(std::abs(run.qd[k][j]));
        y.push_back(spec.mode == BandMode::kWidened ? std::abs(dev) : dev);
      }
    }
    th.k4[j] = spec.table_speed > 0.0 ? 0.0 : Slope(x, y);
    if (spec.mode == BandMode::kShifted && spec.table_speed <= 0.0 && !x.empty()) {
      // The fitted line's intercept moves the centre: r0 + K4|q̇| fits r.
      double mx = 0, my = 0;
      for (std::size_t k = 0; k < x.size(); ++k) {
        mx += x[k];
        my += y[k];
      }
      const double b = (my - th.k4[j] * mx) / static_cast<double>(x.size());
      th.r0[j] += b;
      for (double& v : y) v -= b;
    }
    double worst = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double rest = spec.mode == BandMode::kWidened ? y[k] - th.k4[j] * x[k] : std::abs(y[k] - th.k4[j] * x[k]);
      worst = std::max(worst, rest);
    }
    th.k5[j] = worst * (1.0 + spec.margin) + spec.margin_abs;
  }
  return th;
}

}  // namespace
}  // namespace cdi::sim
