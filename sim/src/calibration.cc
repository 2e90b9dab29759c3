#include "cdi/sim/calibration.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cdi/model/arm_dynamics.h"

namespace cdi {
namespace {

struct Run {
  double speed;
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

// Runs the calibration motions once with every observer of `base` watching:
// the constant speeds, then the reversal motions (speed −1: no r0 table
// applies to them). runs[i] are observer i's runs.
std::vector<std::vector<Run>> CalibrationRuns(const ClosedLoopSetup& base, const CalibrationSpec& spec) {
  const int n = base.arm.num_joints();
  std::vector<std::pair<double, Trajectory>> motions;
  for (double v : spec.speeds) motions.emplace_back(v, FreeMotion(n, v, spec.duration).trajectory);
  for (const Trajectory& m : spec.reversal_motions) motions.emplace_back(-1.0, m);
  std::vector<std::vector<Run>> runs(base.observers.size());
  for (const auto& [speed, motion] : motions) {
    for (std::uint64_t seed : spec.seeds) {
      const ClosedLoopTrace tr = RunClosedLoop(MotionSetup(base, motion, seed, spec));
      for (std::size_t i = 0; i < runs.size(); ++i) {
        Run run{speed, {}, {}, {}, {}, {}};
        for (std::size_t k = 0; k < tr.t.size(); ++k) {
          if (tr.t[k] < spec.settle) continue;
          run.t.push_back(tr.t[k]);
          run.r.push_back(tr.observers[i].r[k]);
          run.qd.push_back(tr.qd[k]);
          run.g.push_back(tr.observers[i].statistic[k]);
          run.scale.push_back(tr.observers[i].band_scale[k]);
        }
        runs[i].push_back(std::move(run));
      }
    }
  }
  return runs;
}

// The same from recordings: every observer run over each recorded sequence.
std::vector<std::vector<Run>> RecordedRuns(const ArmModel& arm, const std::vector<ObserverConfig>& observers,
                                           const std::vector<std::vector<MeasuredState>>& recordings, double period,
                                           const CalibrationSpec& spec) {
  std::vector<std::vector<Run>> runs(observers.size());
  for (std::size_t i = 0; i < observers.size(); ++i) {
    for (const std::vector<MeasuredState>& rec : recordings) {
      ResidualDetector det(observers[i], arm, period);
      Run run{0.0, {}, {}, {}, {}, {}};
      for (const MeasuredState& x : rec) {
        const JointVector& r = det.Update(x);
        if (x.time - rec.front().time < spec.settle) continue;
        run.t.push_back(x.time);
        run.r.push_back(r);
        run.qd.push_back(x.qd);
        run.g.push_back(det.statistic());
        run.scale.push_back(det.band_scale());
      }
      runs[i].push_back(std::move(run));
    }
  }
  return runs;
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
  for (const Run& run : runs) {
    for (double v : run.g) g = std::max(g, v);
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
  const double level = GumbelLevel(maxima, spec.target_rate_per_hour * spec.block / 3600.0);
  if (joint) {
    th->joint_limit = level;
  } else {
    th->k4 *= level;
    th->k5 *= level;
  }
}

}  // namespace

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

JointVector FitFrictionCorrection(const ClosedLoopSetup& base, const CalibrationSpec& spec) {
  if (spec.reversal_motions.empty() || base.observers.empty()) return JointVector();
  const int n = base.arm.num_joints();
  // The fitting observer: first order, the detectors' model.
  ObserverConfig fit = base.observers[0];
  fit.name = "friction_fit";
  fit.gains.kind = ObserverKind::kFirstOrder;
  fit.gains.k1 = JointVector::Constant(n, spec.friction_fit_gain);
  fit.gains.k2 = fit.gains.k3 = JointVector::Zero(n);
  fit.friction_compensation = true;
  fit.friction_correction = JointVector();
  const ArmModel model = fit.Model(base.arm);
  const double dt = base.plant.control_period;
  const double a = 1.0 - std::exp(-spec.friction_fit_gain * dt);  // the observer's own first-order response
  // Normal equations of r_j = a_j + b_j F[τ̂_f]_j + c_j F[τ̂_dyn]_j per joint.
  std::vector<Eigen::Matrix3d> ata(static_cast<std::size_t>(n), Eigen::Matrix3d::Zero());
  std::vector<Eigen::Vector3d> atb(static_cast<std::size_t>(n), Eigen::Vector3d::Zero());
  for (const Trajectory& motion : spec.reversal_motions) {
    for (std::uint64_t seed : spec.seeds) {
      ClosedLoopSetup s = MotionSetup(base, motion, seed, spec);
      s.observers = {fit};
      const ClosedLoopTrace tr = RunClosedLoop(s);
      JointVector friction = JointVector::Zero(n), dynamics = JointVector::Zero(n), q, qd, qdd;
      for (std::size_t k = 0; k < tr.t.size(); ++k) {
        motion.Evaluate(tr.t[k], &q, &qd, &qdd);
        friction += a * (JointFrictionTorque(model, qd) - friction);
        const JointVector rigid_body =
            MassMatrix(model, q) * qdd + CoriolisMatrix(model, q, qd) * qd + GravityTorque(model, q);
        dynamics += a * (rigid_body - dynamics);
        if (tr.t[k] < spec.settle) continue;
        for (int j = 0; j < n; ++j) {
          const Eigen::Vector3d row(1.0, friction[j], dynamics[j]);
          ata[static_cast<std::size_t>(j)] += row * row.transpose();
          atb[static_cast<std::size_t>(j)] += row * tr.observers[0].r[k][j];
        }
      }
    }
  }
  JointVector correction(n);
  for (int j = 0; j < n; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const auto ldlt = ata[i].ldlt();
    const double b = ldlt.info() == Eigen::Success && ldlt.isPositive() ? ldlt.solve(atb[i])[1] : 0.0;
    correction[j] = std::clamp(1.0 - b, 0.05, 20.0);
  }
  return correction;
}

namespace {
// The setup with every detector's model friction corrected.
ClosedLoopSetup Corrected(const ClosedLoopSetup& base, const JointVector& correction) {
  ClosedLoopSetup s = base;
  if (correction.size() == 0) return s;
  for (ObserverConfig& c : s.observers) c = c.Compensated(correction);
  return s;
}
}  // namespace

Threshold Calibrate(const ClosedLoopSetup& base, std::size_t index, const CalibrationSpec& spec) {
  ClosedLoopSetup one = base;
  one.observers = {base.observers.at(index)};
  const JointVector correction = FitFrictionCorrection(one, spec);
  const bool joint = base.observers.at(index).gains.kind == ObserverKind::kMomentumGlr;
  const std::vector<Run> runs = CalibrationRuns(Corrected(one, correction), spec)[0];
  Threshold th = joint ? FitJointTest(runs, base.arm.num_joints(), spec) : Fit(runs, base.arm.num_joints(), spec);
  if (spec.target_rate_per_hour > 0.0) ApplyTargetRate(runs, joint, spec, &th);
  th.friction_correction = correction;
  return th;
}

namespace {
std::vector<Threshold> FitAll(const std::vector<ObserverConfig>& observers, int n,
                              const std::vector<std::vector<Run>>& all, const CalibrationSpec& spec) {
  std::vector<Threshold> out;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const bool joint = observers[i].gains.kind == ObserverKind::kMomentumGlr;
    out.push_back(joint ? FitJointTest(all[i], n, spec) : Fit(all[i], n, spec));
    if (spec.target_rate_per_hour > 0.0) ApplyTargetRate(all[i], joint, spec, &out.back());
  }
  return out;
}
}  // namespace

std::vector<Threshold> CalibrateAll(const ClosedLoopSetup& base, const CalibrationSpec& spec) {
  // One correction for every detector: they share the model (its errors).
  const JointVector correction = FitFrictionCorrection(base, spec);
  std::vector<Threshold> out =
      FitAll(base.observers, base.arm.num_joints(), CalibrationRuns(Corrected(base, correction), spec), spec);
  for (Threshold& th : out) th.friction_correction = correction;
  return out;
}

std::vector<Threshold> CalibrateFromRecordings(const ArmModel& arm, const std::vector<ObserverConfig>& observers,
                                               const std::vector<std::vector<MeasuredState>>& recordings,
                                               double period, const CalibrationSpec& spec) {
  if (recordings.empty()) throw std::invalid_argument("CalibrateFromRecordings: no recording");
  CalibrationSpec constant = spec;
  constant.table_speed = 0.0;  // a recording's motion has no known period: constant r0
  return FitAll(observers, arm.num_joints(), RecordedRuns(arm, observers, recordings, period, constant), constant);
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
  th.r0 /= static_cast<double>(count);
  if (spec.table_speed > 0.0) {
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
      const double rest = spec.mode == BandMode::kWidened ? y[k] - th.k4[j] * x[k]
                                                           : std::abs(y[k] - th.k4[j] * x[k]);
      worst = std::max(worst, rest);
    }
    th.k5[j] = worst * (1.0 + spec.margin) + spec.margin_abs;
  }
  return th;
}

}  // namespace
}  // namespace cdi
