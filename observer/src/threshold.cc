#include "cdi/observer/threshold.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "cdi/common/atomic_file.h"
#include "cdi/common/config.h"
#include "cdi/model/arm_parameters.h"
#include "cdi/model/chain_parameters.h"

namespace cdi::observer {

using common::ConfigNode;
using common::WriteFileAtomically;
using model::JointVector;
using model::kChainParametersPerLink;
using model::kParametersPerLink;

const char* BandModeName(BandMode m) { return m == BandMode::kShifted ? "shifted" : "widened"; }

JointVector Threshold::R0(double t) const {
  if (table_time.empty()) return r0;
  if (table_period > 0.0) t = std::fmod(t, table_period);
  if (t <= table_time.front()) return table_r0.front();
  if (t >= table_time.back()) return table_r0.back();
  const auto it = std::upper_bound(table_time.begin(), table_time.end(), t);
  const auto i = static_cast<std::size_t>(it - table_time.begin());
  const double w = (t - table_time[i - 1]) / (table_time[i] - table_time[i - 1]);
  return (1.0 - w) * table_r0[i - 1] + w * table_r0[i];
}

void Threshold::Band(double t, const JointVector& qd, JointVector* lower, JointVector* upper) const {
  if (t < active_after) {
    *lower = JointVector::Constant(qd.size(), -std::numeric_limits<double>::infinity());
    *upper = JointVector::Constant(qd.size(), std::numeric_limits<double>::infinity());
    return;
  }
  const JointVector c = R0(t);
  const JointVector speed = k4.cwiseProduct(qd.cwiseAbs());
  if (mode == BandMode::kShifted) {
    *lower = c + speed - k5;
    *upper = c + speed + k5;
  } else {
    *lower = c - speed - k5;
    *upper = c + speed + k5;
  }
}

void Threshold::Band(double t, const JointVector& qd, const JointVector& scale, JointVector* lower,
                     JointVector* upper) const {
  if (joint_limit <= 0.0) {
    Band(t, qd, lower, upper);
    return;
  }
  if (t < active_after) {
    *lower = JointVector::Constant(qd.size(), -std::numeric_limits<double>::infinity());
    *upper = JointVector::Constant(qd.size(), std::numeric_limits<double>::infinity());
    return;
  }
  const JointVector c = R0(t);
  const JointVector half = std::sqrt(joint_limit) * scale;
  *lower = c - half;
  *upper = c + half;
}

double Threshold::JointBandSigmas() const { return joint_limit > 0.0 ? std::sqrt(joint_limit) : 0.0; }

Threshold LoadThreshold(const std::string& path, int n) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  Threshold th;
  if (!root.Has("identity")) {
    root.Fail("identity", "<missing>",
              "the detector, arm and sensor this threshold was calibrated for: regenerate the file with "
              "cdi-calibrate --arm A --observer O [--sensor S] --out " +
                  path);
  }
  {
    const ConfigNode id = root.GetChild("identity");
    const ConfigNode d = id.GetChild("detector");
    th.identity.detector_kind = d.GetString("kind");
    th.identity.detector_name = d.GetString("name");
    th.identity.detector_hash = d.GetString("hash");
    d.Finish();
    const ConfigNode a = id.GetChild("arm");
    th.identity.arm_name = a.GetString("name");
    th.identity.arm_kind = a.GetString("kind", {"rigid", "flexible"});
    th.identity.arm_joints = a.GetInt("joints", 1, 64);
    th.identity.arm_hash = a.GetString("hash");
    if (th.identity.arm_joints != n) {  // said before the bands' lengths are read
      a.Fail("joints", std::to_string(th.identity.arm_joints),
             std::to_string(n) + " (the --arm's joints): this threshold was calibrated for the " +
                 th.identity.arm_kind + " arm '" + th.identity.arm_name + "' with " +
                 std::to_string(th.identity.arm_joints) + " joints; calibrate one for it with cdi-calibrate");
    }
    a.Finish();
    const ConfigNode se = id.GetChild("sensor");
    th.identity.sensor_name = se.GetString("name");
    th.identity.sensor_hash = se.GetString("hash");
    th.identity.sample_period = id.GetDoubleOr("sample_period", 0.0, 1e-6, 10.0);
    se.Finish();
    id.Finish();
  }
  th.mode = root.GetString("mode", {"shifted", "widened"}) == "shifted" ? BandMode::kShifted : BandMode::kWidened;
  th.r0 = root.GetVector("r0", n, -1e4, 1e4);
  th.k4 = root.GetVector("k4", n, 0.0, 1e4);
  th.k5 = root.GetVector("k5", n, 0.0, 1e4);
  th.active_after = root.GetDouble("active_after", 0.0, 1e5);
  th.joint_limit = root.GetDoubleOr("joint_limit", 0.0, 0.0, 1e12);
  if (root.Has("model_parameters")) {
    // A planar arm's π (arm_parameters.h) or a chain's (chain_parameters.h).
    th.model_parameters = root.GetVector("model_parameters", -1, -1e6, 1e6);
    const Eigen::Index size = th.model_parameters.size();
    if (size != kParametersPerLink * n && size != kChainParametersPerLink * n) {
      root.Fail("model_parameters", std::to_string(size) + " values",
                std::to_string(kParametersPerLink * n) + " (a planar arm's " + std::to_string(kParametersPerLink) +
                    " per link) or " + std::to_string(kChainParametersPerLink * n) + " (a chain's " +
                    std::to_string(kChainParametersPerLink) + " per link) for " + std::to_string(n) + " joints");
    }
    const int per_link = size == kParametersPerLink * n ? kParametersPerLink : kChainParametersPerLink;
    for (int i = 0; i < n; ++i) {
      const double m = th.model_parameters[per_link * i];
      if (!(m > 0.0))
        root.Fail("model_parameters", std::to_string(m), "a positive mass for link " + std::to_string(i + 1));
    }
  }
  if (root.Has("r0_table")) {
    const ConfigNode t = root.GetChild("r0_table");
    th.table_period = t.GetDouble("period", 0.0, 1e5);
    const Eigen::VectorXd time = t.GetVector("time", -1, 0.0, 1e6);
    const std::vector<ConfigNode> cols = t.GetChildList("joints", n);
    if (static_cast<int>(cols.size()) != n)
      t.Fail("joints", std::to_string(cols.size()), std::to_string(n) + " entries");
    std::vector<Eigen::VectorXd> values;
    for (const ConfigNode& c : cols) {
      values.push_back(c.GetVector("r0", static_cast<int>(time.size()), -1e4, 1e4));
      c.Finish();
    }
    for (Eigen::Index k = 0; k < time.size(); ++k) {
      if (k > 0 && !(time[k] > time[k - 1])) t.Fail("time", std::to_string(time[k]), "strictly increasing times");
      th.table_time.push_back(time[k]);
      JointVector v(n);
      for (int i = 0; i < n; ++i) v[i] = values[static_cast<std::size_t>(i)][k];
      th.table_r0.push_back(v);
    }
    t.Finish();
  }
  root.Finish();
  return th;
}

void SaveThreshold(const Threshold& th, const std::string& path, const std::string& comment, const std::string& tool) {
  std::ostringstream f;
  f << std::setprecision(17);  // exact round trip: a replay uses the very band
  f << "# Dynamic threshold (paper eq. 15), written by cdi-calibrate.\n";
  for (std::size_t a = 0, b; a < comment.size(); a = b + 1) {
    b = comment.find('\n', a);
    if (b == std::string::npos) b = comment.size();
    f << "# " << comment.substr(a, b - a) << "\n";
  }
  auto list = [&](const Eigen::VectorXd& v) {
    f << "[";
    for (Eigen::Index i = 0; i < v.size(); ++i) f << (i ? ", " : "") << v[i];
    f << "]";
  };
  const ThresholdIdentity& id = th.identity;
  if (id.detector_kind.empty() || id.arm_name.empty()) {
    throw std::invalid_argument(path +
                                ": a threshold without identity (detector, arm, sensor): expected "
                                "MakeThresholdIdentity before SaveThreshold");
  }
  auto quoted = [](const std::string& v) { return "'" + v + "'"; };
  f << "identity:   # what it was calibrated for; cdi-observer refuses another detector or arm\n"
    << "  detector: {kind: " << id.detector_kind << ", name: " << quoted(id.detector_name) << ", hash: '"
    << id.detector_hash << "'}\n"
    << "  arm: {name: " << quoted(id.arm_name) << ", kind: " << id.arm_kind << ", joints: " << id.arm_joints
    << ", hash: '" << id.arm_hash << "'}\n"
    << "  sensor: {name: " << quoted(id.sensor_name) << ", hash: '" << id.sensor_hash << "'}\n";
  if (id.sample_period > 0.0) {
    f << "  sample_period: " << id.sample_period
      << "   # [s] the detector's nominal period; cdi-observer refuses another\n";
  }
  f << "mode: " << BandModeName(th.mode) << "   # shifted | widened\n";
  f << "r0: ";
  list(th.r0);
  f << "   # [N·m]\nk4: ";
  list(th.k4);
  f << "   # [N·m·s/rad]\nk5: ";
  list(th.k5);
  f << "   # [N·m]\nactive_after: " << th.active_after << "   # no detection before [s]\n";
  if (th.joint_limit > 0.0) f << "joint_limit: " << th.joint_limit << "   # joint test: alarm when g exceeds it\n";
  if (th.model_parameters.size() == kParametersPerLink * th.r0.size()) {
    f << "# The detector's identified model, per link: m [kg], m·c_x, m·c_y [kg·m], I_O [kg·m²],\n"
         "# f_v [N·m·s/rad], f_c [N·m] (cdi/model/arm_parameters.h).\n";
  } else if (th.model_parameters.size() > 0) {
    f << "# The detector's identified model, per link: m [kg], m·c_x, m·c_y, m·c_z [kg·m], I_xx, I_xy, I_yy,\n"
         "# I_xz, I_yz, I_zz about the link origin [kg·m²], f_v [N·m·s/rad], f_c [N·m] "
         "(cdi/model/chain_parameters.h).\n";
  }
  if (th.model_parameters.size() > 0) {
    f << "model_parameters: ";
    list(th.model_parameters);
    f << "\n";
  }
  if (!th.table_time.empty()) {
    f << "r0_table:\n  period: " << th.table_period << "   # [s], 0 = not periodic\n  time: [";
    for (std::size_t k = 0; k < th.table_time.size(); ++k) f << (k ? ", " : "") << th.table_time[k];
    f << "]\n  joints:\n";
    for (Eigen::Index i = 0; i < th.r0.size(); ++i) {
      f << "    - r0: [";
      for (std::size_t k = 0; k < th.table_r0.size(); ++k) f << (k ? ", " : "") << th.table_r0[k][i];
      f << "]\n";
    }
  }
  WriteFileAtomically(path, f.str(), tool);
}

}  // namespace cdi::observer
