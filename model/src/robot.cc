#include "cdi/model/robot.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "cdi/common/config.h"
#include "cdi/model/arm.h"
#include "cdi/model/arm_model.h"
#include "urdf_internal.h"

#ifndef CDI_DEFAULT_VENV
#define CDI_DEFAULT_VENV ""
#endif

namespace cdi::model {

using common::ConfigNode;
namespace {

namespace fs = std::filesystem;

// The most files in one chain of 'extends', the file loaded included.
constexpr int kMaxExtendsFiles = 8;

// Every top-level key of a robot YAML (docs/guides/own-robot.md).
const std::vector<std::string> kRobotKeys = {"name",          "kind",       "urdf",
                                             "extends",       "root_link",  "tip_link",
                                             "locked_joints", "gravity",    "coulomb_smoothing_velocity",
                                             "base",          "tool",       "joints",
                                             "links",         "flexibility"};

// The files of one robot, most specific first (the file loaded, then the
// one it extends, ...). A top-level key is read from the first file that
// has it; every file marks it as read so Finish() accepts it.
class Layers {
 public:
  explicit Layers(const std::string& path) {
    std::string at = path;
    for (int depth = 0;; ++depth) {
      for (const std::string& seen : files_) {
        if (fs::weakly_canonical(seen) == fs::weakly_canonical(at)) {
          nodes_.back().Fail("extends", at, "a file not already in the chain of 'extends' (a loop)");
        }
      }
      if (depth >= kMaxExtendsFiles) {
        nodes_.back().Fail("extends", at,
                           "at most " + std::to_string(kMaxExtendsFiles) +
                               " files in a chain of 'extends' (the file loaded included)");
      }
      nodes_.push_back(ConfigNode::LoadFile(at));
      files_.push_back(at);
      const ConfigNode& n = nodes_.back();
      // A misspelt key is named as unknown, before a required key is missed.
      n.RequireKnownKeys(kRobotKeys);
      if (!n.Has("extends")) break;
      const std::string next = n.GetString("extends");
      at = (fs::path(at).parent_path() / next).string();
      if (!fs::is_regular_file(at)) n.Fail("extends", next, "a robot YAML file (looked for " + at + ")");
    }
  }

  // The file that gives `key` (the first file if none does).
  const ConfigNode& From(const std::string& key) const {
    const ConfigNode* found = nullptr;
    for (const ConfigNode& n : nodes_) {
      if (n.Has(key) && found == nullptr) found = &n;
    }
    return found != nullptr ? *found : nodes_.front();
  }

  bool Has(const std::string& key) const {
    bool any = false;
    for (const ConfigNode& n : nodes_) any = n.Has(key) || any;
    return any;
  }

  void Finish() const {
    for (const ConfigNode& n : nodes_) n.Finish();
  }

  /// The files, most specific first.
  const std::vector<std::string>& files() const { return files_; }

  std::string Describe() const {
    std::string s = files_.front();
    for (std::size_t i = 1; i < files_.size(); ++i) s += (i == 1 ? " (extends " : ", ") + files_[i];
    return s + (files_.size() > 1 ? ")" : "");
  }

 private:
  std::vector<ConfigNode> nodes_;
  std::vector<std::string> files_;
};

std::string ResolveUrdf(const ConfigNode& node) {
  const std::string value = node.GetString("urdf");
  const std::string scheme = "package://";
  if (value.rfind(scheme, 0) == 0) {
    const std::string rest = value.substr(scheme.size());
    // package://<package>/<path in it>: a '..' would leave the package.
    const fs::path inside(rest);
    const bool escapes = std::any_of(inside.begin(), inside.end(), [](const fs::path& part) { return part == ".."; });
    if (escapes || inside.is_absolute()) {
      node.Fail("urdf", value,
                "package://<package>/<path inside it>, without '..' components and not absolute "
                "(a package:// path stays inside its package)");
    }
    std::string searched;
    for (const std::string& dir : PackageSearchPath()) {
      const fs::path candidate = fs::path(dir) / rest;
      if (fs::is_regular_file(candidate)) return candidate.string();
      searched += (searched.empty() ? "" : ", ") + candidate.string();
    }
    node.Fail("urdf", value,
              "a URDF file at <dir>/" + rest +
                  " for a <dir> of CDI_PACKAGE_PATH or the venv's cmeel.prefix/share; "
                  "searched: " +
                  (searched.empty() ? std::string("nowhere (no directory to search)") : searched) +
                  " (scripts/setup.sh installs example-robot-data; or set CDI_PACKAGE_PATH)");
  }
  const fs::path p = fs::path(value).is_absolute() ? fs::path(value) : fs::path(node.file()).parent_path() / value;
  if (!fs::is_regular_file(p)) node.Fail("urdf", value, "a URDF file (looked for " + p.string() + ")");
  return p.string();
}

Eigen::Isometry3d ReadPose(const ConfigNode& parent, const std::string& key) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  if (!parent.Has(key)) return x;
  const ConfigNode n = parent.GetChild(key);
  x.translation() = n.GetVectorOr("xyz", Eigen::Vector3d::Zero(), 3, -100.0, 100.0);
  x.linear() = RotationFromRpy(n.GetVectorOr("rpy", Eigen::Vector3d::Zero(), 3, -10.0, 10.0));
  n.Finish();
  return x;
}

MassProperties ReadInertial(const ConfigNode& n) {
  MassProperties m;
  m.mass = n.GetDouble("mass", 0.0, 1e4);
  m.com = n.GetVector("com", 3, -10.0, 10.0);
  const Eigen::VectorXd v = n.GetVector("inertia", 6, -1e3, 1e3);
  m.inertia_com << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m.inertia_com).eigenvalues();
  const double tol = 1e-12 * (1.0 + ev.cwiseAbs().maxCoeff());
  std::string text;
  for (int k = 0; k < 6; ++k) text += (k == 0 ? "" : ", ") + std::to_string(v[k]);
  if (ev.minCoeff() < -tol || ev[0] + ev[1] < ev[2] - tol) {
    n.Fail("inertia", "[" + text + "]",
           "[ixx, ixy, ixz, iyy, iyz, izz] of a positive semi-definite inertia about the COM whose "
           "principal moments "
           "satisfy the triangle inequality [kg·m²]");
  }
  n.Finish();
  return m;
}

bool IsPlanarArmFile(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return false;  // LoadRobot's ConfigNode reports it
  try {
    const YAML::Node n = YAML::LoadFile(path);
    return n.IsMap() && n["links"].IsSequence() && !n["urdf"] && !n["extends"];
  } catch (const YAML::Exception&) {
    return false;  // LoadRobot's ConfigNode reports it
  }
}

}  // namespace

std::vector<std::string> PackageSearchPath() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("CDI_PACKAGE_PATH")) {
    std::string s = env;
    for (std::size_t start = 0; start <= s.size();) {
      const std::size_t end = std::min(s.find(':', start), s.size());
      if (end > start) dirs.push_back(s.substr(start, end - start));
      start = end + 1;
    }
  }
  const fs::path lib = fs::path(CDI_DEFAULT_VENV) / "lib";
  std::error_code ec;
  std::vector<std::string> venv;
  if (!std::string(CDI_DEFAULT_VENV).empty() && fs::is_directory(lib, ec)) {
    for (const auto& entry : fs::directory_iterator(lib, ec)) {
      const std::string name = entry.path().filename().string();
      const fs::path share = entry.path() / "site-packages" / "cmeel.prefix" / "share";
      if (name.rfind("python3", 0) == 0 && fs::is_directory(share, ec)) venv.push_back(share.string());
    }
  }
  std::sort(venv.begin(), venv.end());
  dirs.insert(dirs.end(), venv.begin(), venv.end());
  return dirs;
}

Arm LoadArm(const std::string& path) {
  if (IsPlanarArmFile(path)) {
    Arm arm(LoadArmModel(path));
    arm.chain.source = path;
    arm.chain.source_files = {path};
    return arm;
  }
  return Arm(LoadRobot(path));
}

SerialChain LoadRobot(const std::string& yaml_path) {
  if (IsPlanarArmFile(yaml_path)) {
    SerialChain chain = ToSerialChain(LoadArmModel(yaml_path));
    chain.source = yaml_path;
    chain.source_files = {yaml_path};
    ValidateSerialChain(chain);
    return chain;
  }
  const Layers layers(yaml_path);
  const std::string name = layers.From("name").GetString("name");
  const bool flexible = layers.From("kind").GetString("kind", {"rigid", "flexible"}) == "flexible";

  const std::string urdf = ResolveUrdf(layers.From("urdf"));
  UrdfChainOptions options;
  options.root_link = layers.From("root_link").GetStringOr("root_link", "");
  options.tip_link = layers.From("tip_link").GetString("tip_link");
  for (const ConfigNode& l : layers.From("locked_joints").GetChildList("locked_joints")) {
    const std::string joint = l.GetString("joint");
    if (options.locked_joints.count(joint) != 0) l.Fail("joint", joint, "each joint locked once");
    options.locked_joints[joint] = l.GetDouble("position", -1e3, 1e3);
    l.Finish();
  }
  SerialChain chain;
  try {
    chain = internal::ReadUrdfChain(urdf, options);
  } catch (const internal::UrdfOptionError& e) {
    layers.From(e.option).Fail(e.option, e.value, e.expected + " (URDF " + urdf + ")");
  }
  chain.name = name;
  chain.source = layers.Describe() + ", URDF " + urdf;
  chain.source_files = layers.files();
  chain.source_files.push_back(urdf);
  chain.flexible = flexible;
  chain.gravity = layers.From("gravity").GetVectorOr("gravity", Eigen::Vector3d(0.0, 0.0, -9.81), 3, -100.0, 100.0);
  chain.coulomb_smoothing_velocity =
      layers.From("coulomb_smoothing_velocity").GetDoubleOr("coulomb_smoothing_velocity", 0.01, 1e-6, 10.0);
  chain.base = ReadPose(layers.From("base"), "base") * chain.base;
  chain.tool = chain.tool * ReadPose(layers.From("tool"), "tool");

  const ConfigNode joints = layers.From("joints").GetChild("joints");
  for (ChainJoint& j : chain.joints) {
    const ConfigNode n = joints.GetChild(j.name);
    n.RequireKnownKeys({"viscous_friction", "coulomb_friction", "effort_limit", "velocity_limit"});
    j.viscous_friction = n.GetDouble("viscous_friction", 0.0, 1e4);
    j.coulomb_friction = n.GetDouble("coulomb_friction", 0.0, 1e4);
    j.effort_limit = n.GetDoubleOr("effort_limit", j.effort_limit, 0.0, 1e5);
    j.velocity_limit = n.GetDoubleOr("velocity_limit", j.velocity_limit, 0.0, 1e3);
    if (n.Has("velocity_limit") && !(j.velocity_limit > 0.0)) {
      n.Fail("velocity_limit", n.GetString("velocity_limit"),
             "a velocity limit > 0 [rad/s | m/s] (leave the key out to keep the URDF's)");
    }
    n.Finish();
  }
  joints.Finish();

  if (layers.Has("links")) {
    const ConfigNode links = layers.From("links").GetChild("links");
    for (ChainJoint& j : chain.joints) {
      for (BodyPart& part : j.bodies) {
        if (!links.Has(part.name)) continue;
        const ConfigNode n = links.GetChild(part.name);
        if (n.Has("inertial")) part.inertia = ReadInertial(n.GetChild("inertial"));
        for (const ConfigNode& s : n.GetChildList("collision_spheres")) {
          CollisionSphere sphere;
          sphere.center = part.pose * Eigen::Vector3d(s.GetVector("center", 3, -10.0, 10.0));
          sphere.radius = s.GetDouble("radius", 1e-4, 10.0);
          s.Finish();
          j.collision.push_back(sphere);
        }
        n.Finish();
      }
    }
    links.Finish();
  }

  if (flexible) {
    const ConfigNode flex = layers.From("flexibility").GetChild("flexibility");
    for (const ChainJoint& j : chain.joints) {
      const ConfigNode f = flex.GetChild(j.name);
      f.RequireKnownKeys({"rotor_inertia", "stiffness", "damping", "motor_viscous_friction", "motor_coulomb_friction"});
      JointFlexibility x;
      x.rotor_inertia = f.GetDouble("rotor_inertia", 1e-9, 1e3);
      x.stiffness = f.GetDouble("stiffness", 1e-3, 1e9);
      x.damping = f.GetDouble("damping", 0.0, 1e6);
      x.motor_viscous_friction = f.GetDouble("motor_viscous_friction", 0.0, 1e3);
      x.motor_coulomb_friction = f.GetDouble("motor_coulomb_friction", 0.0, 1e3);
      f.Finish();
      chain.flexibility.push_back(x);
    }
    flex.Finish();
  } else if (layers.Has("flexibility")) {
    layers.From("flexibility")
        .Fail("flexibility", "a table", "no flexibility table for kind 'rigid' (or kind: flexible)");
  }
  layers.Finish();
  ValidateSerialChain(chain);
  return chain;
}

}  // namespace cdi::model
