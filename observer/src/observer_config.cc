#include "cdi/observer/observer_config.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "cdi/common/atomic_file.h"
#include "cdi/common/config.h"

namespace cdi::observer {

using common::ConfigNode;
using common::WriteFileAtomically;
using model::Arm;
using model::JointVector;
using model::kChainParametersPerLink;
using model::kParametersPerLink;
using model::WithChainParameters;
using model::WithDynamicParameters;
using model::WithFrictionScale;
using model::WithMassScale;

namespace {

// A GLR bank's windows [samples]: increasing whole numbers ≥ 1.
std::vector<int> ReadWindows(const ConfigNode& root, const char* key) {
  const Eigen::VectorXd w = root.GetVector(key, -1, 1.0, 10000.0);
  std::vector<int> out;
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    if (w[i] != std::round(w[i]) || (i > 0 && w[i] <= w[i - 1])) {
      root.Fail(key, std::to_string(w[i]), "increasing whole numbers of samples");
    }
    out.push_back(static_cast<int>(w[i]));
  }
  return out;
}

// The same list as YAML text: "[4, 8]".
std::string WindowsText(const std::vector<int>& w) {
  std::string out = "[";
  for (std::size_t i = 0; i < w.size(); ++i) out += (i ? ", " : "") + std::to_string(w[i]);
  return out + "]";
}

}  // namespace

Arm ObserverConfig::Model(const Arm& nominal_arm) const {
  const Arm m = WithFrictionScale(WithMassScale(nominal_arm, model_mass_scale), model_friction_scale);
  if (identified_parameters.size() == 0) return m;
  if (m.planar) return Arm(WithDynamicParameters(*m.planar, identified_parameters));
  if (identified_parameters.size() != kChainParametersPerLink * m.num_joints()) {
    throw std::invalid_argument("ObserverConfig::Model: " + std::to_string(identified_parameters.size()) +
                                " identified parameters for " + name + " on the spatial arm " + m.name() +
                                ": expected " + std::to_string(kChainParametersPerLink * m.num_joints()) +
                                " (chain_parameters.h; a planar arm's vector has " +
                                std::to_string(kParametersPerLink) + " per link)");
  }
  return Arm(WithChainParameters(m.chain, identified_parameters));
}

ObserverConfig LoadObserverConfig(const std::string& path, int n) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  ObserverConfig c;
  c.name = root.GetString("name");
  const std::string kind =
      root.GetString("kind", {"first_order", "second_order", "momentum_glr", "sliding_mode", "kalman"});
  if (kind == "sliding_mode") {
    c.gains.kind = ObserverKind::kSlidingMode;
    c.gains.k1 = c.gains.k2 = c.gains.k3 = JointVector::Zero(n);
    c.sliding.t1 = root.GetVectorOrScalar("t1", n, 0.0, 1e6);
    c.sliding.t2 = root.GetVectorOrScalar("t2", n, 0.0, 1e6);
    c.sliding.s1 = root.GetVectorOrScalar("s1", n, 0.0, 1e6);
    c.sliding.s2 = root.GetVectorOrScalar("s2", n, 0.0, 1e12);
  } else if (kind == "kalman") {
    c.gains.kind = ObserverKind::kKalman;
    c.gains.k1 = c.gains.k2 = c.gains.k3 = JointVector::Zero(n);
    c.kalman.torque_rate_variance = root.GetDouble("torque_rate_variance", 1e-12, 1e12);
    c.kalman.velocity_noise_std = root.GetDouble("velocity_noise_std", 1e-12, 1e3);
  } else if (kind == "momentum_glr") {
    c.gains.kind = ObserverKind::kMomentumGlr;
    c.gains.k1 = c.gains.k2 = c.gains.k3 = JointVector::Zero(n);
    c.glr.windows = ReadWindows(root, "windows");
    if (c.glr.windows.empty()) root.Fail("windows", "[]", "at least one window");
    if (root.Has("ramp_windows")) c.glr.ramp_windows = ReadWindows(root, "ramp_windows");
    c.glr.ramp_baseline = root.GetIntOr("ramp_baseline", c.glr.ramp_baseline, 3, 100000);
    c.glr.ramp_trend = root.GetBoolOr("ramp_trend", c.glr.ramp_trend);
    if (root.Has("still_windows")) c.glr.still_windows = ReadWindows(root, "still_windows");
    c.glr.still_baseline = root.GetIntOr("still_baseline", c.glr.still_baseline, 3, 100000);
    c.glr.still_range = root.GetDoubleOr("still_range", c.glr.still_range, 1e-9, 1.0);
    c.glr.balance =
        root.GetStringOr("balance", "link", {"link", "total"}) == "total" ? GlrBalance::kTotal : GlrBalance::kLink;
    c.glr.baseline = root.GetInt("baseline", 3, 100000);
    c.glr.noise_std = root.GetDouble("noise_std", 1e-12, 1.0);
    c.glr.velocity_window = root.GetIntOr("velocity_window", 1, 1, 1000);
    c.glr.velocity_order = root.GetIntOr("velocity_order", 1, 1, 2);
    c.glr.noise_tracking_time = root.GetDoubleOr("noise_tracking_time", c.glr.noise_tracking_time, 0.0, 1e4);
    c.glr.friction_velocity_error =
        root.GetDoubleOr("friction_velocity_error", c.glr.friction_velocity_error, 0.0, 1e3);
    c.glr.max_gap = root.GetDoubleOr("max_gap", c.glr.max_gap, 0.0, 10.0);
    c.glr.long_interval = root.GetDoubleOr("long_interval", c.glr.long_interval, 0.0, 10.0);
  } else if (kind == "first_order") {
    c.gains.kind = ObserverKind::kFirstOrder;
    c.gains.k1 = root.GetVectorOrScalar("k_o", n, 1e-6, 1e6);
    c.gains.k2 = c.gains.k3 = JointVector::Zero(n);
  } else {
    c.gains.kind = ObserverKind::kSecondOrder;
    c.gains.k1 = root.GetVectorOrScalar("k1", n, 0.0, 1e6);
    c.gains.k2 = root.GetVectorOrScalar("k2", n, 1e-6, 1e12);
    c.gains.k3 = root.GetVectorOrScalar("k3", n, 0.0, 1e6);
  }
  c.friction_compensation = root.GetBool("friction_compensation");
  c.model_mass_scale = root.GetDouble("model_mass_scale", 0.5, 2.0);
  c.model_friction_scale = root.GetDoubleOr("model_friction_scale", 1.0, 0.0, 10.0);
  root.Finish();
  return c;
}

std::string ObserverConfigText(const ObserverConfig& c) {
  std::ostringstream f;
  f << std::setprecision(17);
  auto list = [&](const char* key, const JointVector& v, const char* unit) {
    f << key << ": [";
    for (Eigen::Index i = 0; i < v.size(); ++i) f << (i ? ", " : "") << v[i];
    f << "]   # " << unit << "\n";
  };
  f << "name: " << c.name << "\n";
  if (c.gains.kind == ObserverKind::kMomentumGlr) {
    f << "kind: momentum_glr\nwindows: " << WindowsText(c.glr.windows);
    f << "   # [samples]\nbaseline: " << c.glr.baseline << "   # [samples]\nnoise_std: " << c.glr.noise_std
      << "   # [rad]\nvelocity_window: " << c.glr.velocity_window
      << "   # [samples]\nvelocity_order: " << c.glr.velocity_order
      << "\nnoise_tracking_time: " << c.glr.noise_tracking_time
      << "   # [s]\nfriction_velocity_error: " << c.glr.friction_velocity_error << "\n";
    // The sampling keys only where they differ from the defaults: a
    // configuration at the defaults has the text, and so the threshold
    // identity's hash, of one that leaves them out.
    const MomentumGlrConfig defaults;
    if (c.glr.max_gap != defaults.max_gap) f << "max_gap: " << c.glr.max_gap << "   # [s]\n";
    if (c.glr.long_interval != defaults.long_interval) {
      f << "long_interval: " << c.glr.long_interval << "   # [s]\n";
    }
    if (c.glr.balance == GlrBalance::kTotal) f << "balance: total\n";
    if (!c.glr.ramp_windows.empty()) {
      f << "ramp_windows: " << WindowsText(c.glr.ramp_windows)
        << "   # [samples]\nramp_baseline: " << c.glr.ramp_baseline
        << "   # [samples]\nramp_trend: " << (c.glr.ramp_trend ? "true" : "false") << "\n";
    }
    if (!c.glr.still_windows.empty()) {
      f << "still_windows: " << WindowsText(c.glr.still_windows)
        << "   # [samples]\nstill_baseline: " << c.glr.still_baseline
        << "   # [samples]\nstill_range: " << c.glr.still_range << "   # [rad]\n";
    }
  } else if (c.gains.kind == ObserverKind::kSlidingMode) {
    f << "kind: sliding_mode\n";
    list("t1", c.sliding.t1, "[N·m^0.5/s^0.5]");
    list("t2", c.sliding.t2, "[N·m/s]");
    list("s1", c.sliding.s1, "[1/s]");
    list("s2", c.sliding.s2, "[1/s^2]");
  } else if (c.gains.kind == ObserverKind::kKalman) {
    f << "kind: kalman\ntorque_rate_variance: " << c.kalman.torque_rate_variance
      << "   # [(N·m)^2/s]\nvelocity_noise_std: " << c.kalman.velocity_noise_std << "   # [rad/s]\n";
  } else if (c.gains.kind == ObserverKind::kFirstOrder) {
    f << "kind: first_order\n";
    list("k_o", c.gains.k1, "[1/s]");
  } else {
    f << "kind: second_order\n";
    list("k1", c.gains.k1, "[1/s]");
    list("k2", c.gains.k2, "[1/s^2]");
    list("k3", c.gains.k3, "[1/s]");
  }
  f << "friction_compensation: " << (c.friction_compensation ? "true" : "false") << "\n";
  f << "model_mass_scale: " << c.model_mass_scale << "\n";
  f << "model_friction_scale: " << c.model_friction_scale << "\n";
  return f.str();
}

void SaveObserverConfig(const ObserverConfig& c, const std::string& path, const std::string& comment,
                        const std::string& tool) {
  WriteFileAtomically(path, "# " + comment + "\n" + ObserverConfigText(c), tool);
}

}  // namespace cdi::observer
