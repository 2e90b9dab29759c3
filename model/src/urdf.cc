#include "cdi/model/urdf.h"

#include <tinyxml2.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

#include "cdi/common/input_file.h"
#include "urdf_internal.h"

namespace cdi::model {

Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

namespace {

using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;

enum class Type { kFixed, kRevolute, kContinuous, kPrismatic };

struct Link {
  std::string name;
  const XMLElement* element = nullptr;
  MassProperties inertia;
};

struct Joint {
  std::string name;
  std::string path;  // <joint name="...">
  const XMLElement* element = nullptr;
  const XMLElement* limit_element = nullptr;
  Type type = Type::kFixed;
  std::string parent;
  std::string child;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  double lower = -1e300;
  double upper = 1e300;
  double effort = 0.0;
  double velocity = 0.0;
  bool mimic = false;
};

std::string Num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

std::string Quoted(const char* tag, const std::string& name) {
  return "<" + std::string(tag) + " name=\"" + name + "\">";
}

// Whitespace-separated numbers; false if a token is not a number.
bool ParseNumbers(const std::string& text, std::vector<double>* out) {
  std::istringstream in(text);
  std::string token;
  while (in >> token) {
    const char* begin = token.data();
    const char* end = token.data() + token.size();
    if (begin != end && *begin == '+') ++begin;
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(begin, end, v);
    if (ec != std::errc() || ptr != end || begin == end) return false;
    out->push_back(v);
  }
  return true;
}

class Reader {
 public:
  Reader(std::string file, const UrdfChainOptions& options) : file_(std::move(file)), options_(options) {}

  SerialChain Read();

 private:
  [[noreturn]] void Fail(const XMLElement* e, const std::string& path, const std::string& attribute,
                         const std::string& value, const std::string& expected) const {
    std::string msg = file_ + ":" + std::to_string(e != nullptr ? e->GetLineNum() : 0) + ": " + path;
    if (!attribute.empty()) msg += ": attribute '" + attribute + "'";
    msg += ": value '" + value + "': expected " + expected;
    throw UrdfError(msg);
  }

  [[noreturn]] void OptionFail(const std::string& option, const std::string& value, const std::string& expected) const {
    throw internal::UrdfOptionError(file_ + ": option '" + option + "': value '" + value + "': expected " + expected,
                                    option, value, expected);
  }

  std::string Attribute(const XMLElement* e, const std::string& path, const char* name) const {
    const char* v = e->Attribute(name);
    if (v == nullptr) Fail(e, path, name, "<missing>", "this required attribute");
    return v;
  }

  const XMLElement* Child(const XMLElement* e, const std::string& path, const char* tag) const {
    const XMLElement* c = e->FirstChildElement(tag);
    if (c == nullptr) Fail(e, path, "", "<missing>", "a <" + std::string(tag) + "> element");
    return c;
  }

  // `count` finite numbers from attribute `name`, or `fallback` if the attribute is absent.
  std::vector<double> Numbers(const XMLElement* e, const std::string& path, const char* name, std::size_t count,
                              const std::vector<double>& fallback) const {
    const char* v = e->Attribute(name);
    if (v == nullptr) {
      if (fallback.empty()) Fail(e, path, name, "<missing>", "this required attribute");
      return fallback;
    }
    std::vector<double> out;
    const std::string what = count == 1 ? "a number" : std::to_string(count) + " numbers separated by spaces";
    if (!ParseNumbers(v, &out) || out.size() != count) Fail(e, path, name, v, what);
    for (double x : out) {
      if (!std::isfinite(x)) Fail(e, path, name, v, "finite numbers (" + what + ")");
    }
    return out;
  }

  double Number(const XMLElement* e, const std::string& path, const char* name, double fallback, bool required) const {
    return Numbers(e, path, name, 1, required ? std::vector<double>{} : std::vector<double>{fallback})[0];
  }

  // Refuses any of `values` (of attribute `name`) outside [-limit, limit].
  void WithinMagnitude(const XMLElement* e, const std::string& path, const char* name,
                       const std::vector<double>& values, double limit, const std::string& what) const {
    for (double x : values) {
      if (std::abs(x) > limit)
        Fail(e, path, name, e->Attribute(name), what + " in [-" + Num(limit) + ", " + Num(limit) + "]");
    }
  }

  Eigen::Isometry3d Origin(const XMLElement* parent, const std::string& parent_path) const {
    Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
    const XMLElement* o = parent->FirstChildElement("origin");
    if (o == nullptr) return x;
    const std::string path = parent_path + "/<origin>";
    const std::vector<double> xyz = Numbers(o, path, "xyz", 3, {0.0, 0.0, 0.0});
    const std::vector<double> rpy = Numbers(o, path, "rpy", 3, {0.0, 0.0, 0.0});
    WithinMagnitude(o, path, "xyz", xyz, kMaxUrdfOffset, "offsets [m]");
    WithinMagnitude(o, path, "rpy", rpy, kMaxUrdfAngle, "angles [rad]");
    x.linear() = RotationFromRpy(Eigen::Vector3d(rpy[0], rpy[1], rpy[2]));
    x.translation() = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
    return x;
  }

  MassProperties Inertial(const XMLElement* link, const std::string& link_path) const;
  Joint ReadJoint(const XMLElement* e) const;
  Eigen::Isometry3d Motion(const Joint& j, double q) const;
  double LockedPosition(const Joint& j) const;
  void AddLink(const std::string& name, const Eigen::Isometry3d& pose, std::vector<BodyPart>* parts,
               int skip_joint) const;

  std::string file_;
  const UrdfChainOptions& options_;
  XMLDocument doc_;
  std::string robot_path_;
  const XMLElement* robot_ = nullptr;
  std::map<std::string, Link> links_;
  std::vector<Joint> joints_;
  std::map<std::string, int> parent_joint_;               // child link -> joint
  std::map<std::string, std::vector<int>> child_joints_;  // parent link -> joints
};

MassProperties Reader::Inertial(const XMLElement* link, const std::string& link_path) const {
  MassProperties m;
  const XMLElement* in = link->FirstChildElement("inertial");
  if (in == nullptr) return m;
  const std::string path = link_path + "/<inertial>";
  const Eigen::Isometry3d frame = Origin(in, path);
  const XMLElement* mass = Child(in, path, "mass");
  m.mass = Number(mass, path + "/<mass>", "value", 0.0, true);
  if (m.mass < 0.0 || m.mass > kMaxUrdfMass) {
    Fail(mass, path + "/<mass>", "value", mass->Attribute("value"),
         "a mass >= 0 and <= " + Num(kMaxUrdfMass) + " [kg]");
  }
  m.com = frame.translation();
  const XMLElement* ie = in->FirstChildElement("inertia");
  if (ie == nullptr) {
    if (m.mass > 0.0) Fail(in, path, "", "<missing>", "an <inertia> element (a mass > 0 needs one)");
    return m;
  }
  const std::string ipath = path + "/<inertia>";
  const char* names[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
  double v[6];
  std::string text;
  for (int k = 0; k < 6; ++k) {
    v[k] = Number(ie, ipath, names[k], 0.0, true);
    WithinMagnitude(ie, ipath, names[k], {v[k]}, kMaxUrdfInertia, "a moment or product of inertia [kg·m²]");
    text += (k == 0 ? "" : " ") + std::string(names[k]) + "=" + ie->Attribute(names[k]);
  }
  Eigen::Matrix3d inertia;
  inertia << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia).eigenvalues();
  const double tol = 1e-12 * (1.0 + ev.cwiseAbs().maxCoeff());
  if (ev.minCoeff() < -tol) {
    Fail(ie, ipath, "ixx..izz", text,
         "a positive semi-definite inertia matrix (its eigenvalues are " + Num(ev[0]) + ", " + Num(ev[1]) + ", " +
             Num(ev[2]) + " kg·m²)");
  }
  if (ev[0] + ev[1] < ev[2] - tol) {
    Fail(ie, ipath, "ixx..izz", text,
         "principal moments that satisfy the triangle inequality (" + Num(ev[0]) + " + " + Num(ev[1]) + " < " +
             Num(ev[2]) + " kg·m²)");
  }
  m.inertia_com = frame.linear() * inertia * frame.linear().transpose();
  m.inertia_com = 0.5 * (m.inertia_com + m.inertia_com.transpose());
  return m;
}

Joint Reader::ReadJoint(const XMLElement* e) const {
  Joint j;
  j.element = e;
  j.name = Attribute(e, "<joint>", "name");
  j.path = Quoted("joint", j.name);
  const std::string type = Attribute(e, j.path, "type");
  if (type == "fixed") {
    j.type = Type::kFixed;
  } else if (type == "revolute") {
    j.type = Type::kRevolute;
  } else if (type == "continuous") {
    j.type = Type::kContinuous;
  } else if (type == "prismatic") {
    j.type = Type::kPrismatic;
  } else if (type == "floating" || type == "planar") {
    Fail(e, j.path, "type", type,
         "revolute, continuous, prismatic or fixed (floating and planar joints are not supported: "
         "cdi's arms are "
         "serial chains on a fixed base; give the base pose in the robot YAML's 'base')");
  } else {
    Fail(e, j.path, "type", type, "revolute, continuous, prismatic or fixed");
  }
  j.parent = Attribute(Child(e, j.path, "parent"), j.path + "/<parent>", "link");
  j.child = Attribute(Child(e, j.path, "child"), j.path + "/<child>", "link");
  j.origin = Origin(e, j.path);
  j.mimic = e->FirstChildElement("mimic") != nullptr;
  if (j.type == Type::kFixed) return j;
  if (const XMLElement* a = e->FirstChildElement("axis")) {
    const std::vector<double> xyz = Numbers(a, j.path + "/<axis>", "xyz", 3, {});
    const Eigen::Vector3d axis(xyz[0], xyz[1], xyz[2]);
    if (!(axis.norm() > 1e-12)) Fail(a, j.path + "/<axis>", "xyz", a->Attribute("xyz"), "a non-zero axis");
    j.axis = axis.normalized();
  }
  // URDF: a revolute or prismatic joint has a <limit> (its range, effort and
  // velocity); a continuous one may.
  if (j.type != Type::kContinuous && e->FirstChildElement("limit") == nullptr) {
    Fail(e, j.path, "", "<missing>",
         "a <limit> element (a " + type + " joint has one: lower, upper, effort, velocity; or type continuous)");
  }
  if (const XMLElement* l = e->FirstChildElement("limit")) {
    const std::string lpath = j.path + "/<limit>";
    j.limit_element = l;
    j.effort = Number(l, lpath, "effort", 0.0, false);
    j.velocity = Number(l, lpath, "velocity", 0.0, false);
    if (j.effort < 0.0) Fail(l, lpath, "effort", l->Attribute("effort"), "an effort limit >= 0 [N·m | N]");
    if (j.velocity < 0.0) Fail(l, lpath, "velocity", l->Attribute("velocity"), "a velocity limit >= 0 [rad/s | m/s]");
    if (j.type != Type::kContinuous) {
      // URDF: lower and upper default to 0.
      j.lower = Number(l, lpath, "lower", 0.0, false);
      j.upper = Number(l, lpath, "upper", 0.0, false);
      if (j.lower > j.upper) {
        Fail(l, lpath, "lower", l->Attribute("lower") != nullptr ? l->Attribute("lower") : "0",
             "a lower limit <= the upper limit " + Num(j.upper));
      }
    }
  }
  return j;
}

Eigen::Isometry3d Reader::Motion(const Joint& j, double q) const {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  if (j.type == Type::kRevolute || j.type == Type::kContinuous) {
    m.linear() = Eigen::AngleAxisd(q, j.axis).toRotationMatrix();
  } else if (j.type == Type::kPrismatic) {
    m.translation() = q * j.axis;
  }
  return m;
}

double Reader::LockedPosition(const Joint& j) const {
  const auto it = options_.locked_joints.find(j.name);
  const double q = it == options_.locked_joints.end() ? 0.0 : it->second;
  if (j.type == Type::kFixed) return 0.0;
  if (!std::isfinite(q) || q < j.lower || q > j.upper) {
    const std::string limits = "[" + Num(j.lower) + ", " + Num(j.upper) + "] (" + j.path + ", line " +
                               std::to_string(j.element->GetLineNum()) + ")";
    if (it == options_.locked_joints.end()) {
      OptionFail("locked_joints", "<none for joint '" + j.name + "'>",
                 "a locked position for joint '" + j.name + "': the default 0 is outside its limits " + limits);
    }
    OptionFail("locked_joints", j.name + ": " + Num(q), "a locked position within the joint's limits " + limits);
  }
  return q;
}

void Reader::AddLink(const std::string& name, const Eigen::Isometry3d& pose, std::vector<BodyPart>* parts,
                     int skip_joint) const {
  // Depth first, children in file order, on a stack of its own: a welded
  // subtree may be as deep as the file is long.
  std::vector<std::pair<std::string, Eigen::Isometry3d>> stack{{name, pose}};
  while (!stack.empty()) {
    BodyPart part;
    part.name = std::move(stack.back().first);
    part.pose = stack.back().second;
    stack.pop_back();
    part.inertia = links_.at(part.name).inertia;
    parts->push_back(part);
    const auto children = child_joints_.find(part.name);
    if (children == child_joints_.end()) continue;
    for (auto c = children->second.rbegin(); c != children->second.rend(); ++c) {
      if (*c == skip_joint) continue;
      const Joint& j = joints_[static_cast<std::size_t>(*c)];
      stack.emplace_back(j.child, part.pose * j.origin * Motion(j, LockedPosition(j)));
    }
  }
}

SerialChain Reader::Read() {
  try {  // a FIFO or a device would block or never end: refused by type, unopened
    common::RequireRegularFile(file_, "a URDF file");
  } catch (const common::InputFileError& e) {
    throw UrdfError(e.what());
  }
  const tinyxml2::XMLError err = doc_.LoadFile(file_.c_str());
  if (err == tinyxml2::XML_ERROR_FILE_NOT_FOUND || err == tinyxml2::XML_ERROR_FILE_COULD_NOT_BE_OPENED ||
      err == tinyxml2::XML_ERROR_FILE_READ_ERROR) {
    throw UrdfError(file_ + ": cannot open file: expected a readable URDF file");
  }
  if (err != tinyxml2::XML_SUCCESS) {
    throw UrdfError(file_ + ":" + std::to_string(doc_.ErrorLineNum()) + ": not well-formed XML (" + doc_.ErrorStr() +
                    "): expected a URDF file");
  }
  robot_ = doc_.RootElement();
  if (robot_ == nullptr || std::string(robot_->Name()) != "robot") {
    Fail(robot_, "top level", "", robot_ == nullptr ? "<empty>" : "<" + std::string(robot_->Name()) + ">",
         "a <robot> element");
  }
  const char* robot_name = robot_->Attribute("name");
  robot_path_ = Quoted("robot", robot_name != nullptr ? robot_name : "");

  for (const XMLElement* e = robot_->FirstChildElement("link"); e != nullptr; e = e->NextSiblingElement("link")) {
    Link l;
    l.name = Attribute(e, robot_path_ + "/<link>", "name");
    l.element = e;
    const std::string path = Quoted("link", l.name);
    if (links_.count(l.name) != 0) {
      Fail(e, path, "name", l.name,
           "a unique link name (also defined on line " + std::to_string(links_[l.name].element->GetLineNum()) + ")");
    }
    l.inertia = Inertial(e, path);
    links_[l.name] = l;
  }
  if (links_.empty()) Fail(robot_, robot_path_, "", "no <link>", "at least one <link> element");

  std::map<std::string, int> joint_index;
  for (const XMLElement* e = robot_->FirstChildElement("joint"); e != nullptr; e = e->NextSiblingElement("joint")) {
    Joint j = ReadJoint(e);
    if (joint_index.count(j.name) != 0) {
      Fail(e, j.path, "name", j.name,
           "a unique joint name (also defined on line " +
               std::to_string(joints_[static_cast<std::size_t>(joint_index[j.name])].element->GetLineNum()) + ")");
    }
    const std::pair<const char*, std::string> ends[2] = {{"parent", j.parent}, {"child", j.child}};
    for (const auto& [tag, link] : ends) {
      if (links_.count(link) == 0) {
        Fail(e->FirstChildElement(tag), j.path + "/<" + tag + ">", "link", link, "the name of a <link> of this robot");
      }
    }
    if (parent_joint_.count(j.child) != 0) {
      const Joint& other = joints_[static_cast<std::size_t>(parent_joint_[j.child])];
      Fail(e->FirstChildElement("child"), j.path + "/<child>", "link", j.child,
           "a link with one parent (it is already the child of joint '" + other.name + "', line " +
               std::to_string(other.element->GetLineNum()) + "): a URDF is a tree");
    }
    const int index = static_cast<int>(joints_.size());
    joint_index[j.name] = index;
    parent_joint_[j.child] = index;
    child_joints_[j.parent].push_back(index);
    joints_.push_back(j);
  }

  // Loops: walking up from any link must reach a root. Each walk stops at
  // the first link an earlier walk reached (known to lead to a root), so
  // every link is walked through once: linear in the number of links. A walk
  // that comes back to a link of its own is a loop.
  std::map<std::string, int> walked;  // link -> the walk that reached it first
  int walk = 0;
  for (const auto& entry : links_) {
    ++walk;
    for (std::string at = entry.first;;) {
      const auto [it, fresh] = walked.emplace(at, walk);
      if (!fresh && it->second != walk) break;  // an earlier walk's link: it leads to a root
      if (!fresh) {
        // Back at `at` on this walk: the joints from `at` round to `at` are the loop.
        const Joint& last = joints_[static_cast<std::size_t>(parent_joint_.at(at))];
        std::string cycle;
        std::string l = at;
        for (int shown = 0; shown < 8; ++shown) {
          const Joint& j = joints_[static_cast<std::size_t>(parent_joint_.at(l))];
          cycle += "'" + j.name + "' ";
          l = j.parent;
          if (l == at) break;
        }
        Fail(last.element, last.path, "", "joints " + cycle + "...", "a tree: these joints form a loop");
      }
      const auto up = parent_joint_.find(at);
      if (up == parent_joint_.end()) break;  // a root
      at = joints_[static_cast<std::size_t>(up->second)].parent;
    }
  }

  std::vector<std::string> roots;
  for (const auto& entry : links_) {
    if (parent_joint_.count(entry.first) == 0) roots.push_back(entry.first);
  }
  std::string root = options_.root_link;
  if (root.empty()) {
    if (roots.size() != 1) {
      std::string list;
      for (const auto& r : roots) list += (list.empty() ? "" : ", ") + r;
      Fail(robot_, robot_path_, "", "root links " + list, "one root link (or give root_link)");
    }
    root = roots.front();
  } else if (links_.count(root) == 0) {
    OptionFail("root_link", root, "the name of a <link> in this URDF");
  }
  if (options_.tip_link.empty()) OptionFail("tip_link", "", "the name of the chain's last link");
  if (links_.count(options_.tip_link) == 0) {
    OptionFail("tip_link", options_.tip_link, "the name of a <link> in this URDF");
  }
  for (const auto& locked : options_.locked_joints) {
    const std::string& name = locked.first;
    if (joint_index.count(name) == 0) {
      OptionFail("locked_joints", name, "the name of a <joint> in this URDF");
    }
    const Joint& j = joints_[static_cast<std::size_t>(joint_index[name])];
    if (j.type == Type::kFixed) {
      OptionFail(
          "locked_joints", name,
          "a movable joint to lock (" + j.path + ", line " + std::to_string(j.element->GetLineNum()) + ", is fixed)");
    }
  }

  // The path, tip up to root.
  std::vector<int> path;
  for (std::string at = options_.tip_link; at != root;) {
    const auto p = parent_joint_.find(at);
    if (p == parent_joint_.end()) {
      OptionFail("tip_link", options_.tip_link,
                 "a link below the root link '" + root + "' (the tip's tree root is '" + at + "')");
    }
    path.push_back(p->second);
    at = joints_[static_cast<std::size_t>(p->second)].parent;
  }
  std::reverse(path.begin(), path.end());  // root to tip

  SerialChain chain;
  chain.name = robot_name != nullptr ? robot_name : "";
  chain.source = file_;
  chain.source_files = {file_};
  std::vector<BodyPart> base_parts;                        // welded to the world: no dynamics
  int current = -1;                                        // moving joint whose link the path is in (-1: base)
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // path link in that link's frame
  auto parts = [&]() { return current < 0 ? &base_parts : &chain.joints[static_cast<std::size_t>(current)].bodies; };
  AddLink(root, pose, parts(), path.empty() ? -1 : path.front());
  for (std::size_t k = 0; k < path.size(); ++k) {
    const Joint& j = joints_[static_cast<std::size_t>(path[k])];
    const bool moving = j.type != Type::kFixed && options_.locked_joints.count(j.name) == 0;
    if (moving) {
      if (j.mimic) {
        Fail(j.element->FirstChildElement("mimic"), j.path + "/<mimic>", "", "mimic joint on the chain's path",
             "independent joints from root_link to tip_link (lock this joint, or choose another "
             "tip)");
      }
      ChainJoint c;
      c.name = j.name;
      c.link = j.child;
      c.kind = j.type == Type::kPrismatic ? JointKind::kPrismatic : JointKind::kRevolute;
      c.origin = pose * j.origin;
      c.axis = j.axis;
      c.lower = j.lower;
      c.upper = j.upper;
      c.effort_limit = j.effort;
      c.velocity_limit = j.velocity;
      chain.joints.push_back(c);
      current = static_cast<int>(chain.joints.size()) - 1;
      pose = Eigen::Isometry3d::Identity();
    } else if (current < 0) {
      chain.base = chain.base * j.origin * Motion(j, LockedPosition(j));
    } else {
      pose = pose * j.origin * Motion(j, LockedPosition(j));
    }
    AddLink(j.child, pose, parts(), k + 1 < path.size() ? path[k + 1] : -1);
  }
  chain.tool = pose;
  return chain;
}

}  // namespace

namespace internal {
SerialChain ReadUrdfChain(const std::string& urdf_path, const UrdfChainOptions& options) {
  return Reader(urdf_path, options).Read();
}
}  // namespace internal

SerialChain ChainFromUrdf(const std::string& urdf_path, const UrdfChainOptions& options) {
  SerialChain chain = internal::ReadUrdfChain(urdf_path, options);
  ValidateSerialChain(chain);
  return chain;
}

}  // namespace cdi::model
