#include "cdi/common/config.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "cdi/common/input_file.h"

namespace cdi::common {
namespace {

std::string Describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "<missing>";
  if (n.IsScalar()) return n.Scalar();
  std::ostringstream s;
  s << YAML::Dump(n);
  std::string out = s.str();
  for (char& c : out) {
    if (c == '\n') c = ' ';
  }
  return out.size() > 60 ? out.substr(0, 57) + "..." : out;
}

std::string RangeText(double min, double max) {
  std::ostringstream s;
  s << "[" << min << ", " << max << "]";
  return s.str();
}

// Walks the whole tree once: refuses a repeated key (yaml-cpp keeps both
// copies and node[key] finds the first: the second would be ignored without
// a word) and a tree of more than kMaxConfigNodes nodes. yaml-cpp loads an
// alias as a second reference to its anchor's node, so a few hundred bytes of
// nested aliases stand for a tree of 10^12 nodes; the walk counts every node
// it visits, each alias as the copy it stands for, and stops at the budget.
class KeyWalk {
 public:
  explicit KeyWalk(const std::string& file) : file_(file) {}

  void Walk(const YAML::Node& n, const std::string& path) {
    if (++visited_ > kMaxConfigNodes) {
      throw ConfigError(file_ + ": key '" + (path.empty() ? std::string("<top level>") : path) + "': more than " +
                        std::to_string(kMaxConfigNodes) +
                        " YAML nodes (each alias counted as a copy of its anchor): expected a config file of at most " +
                        std::to_string(kMaxConfigNodes) + " nodes (a tree of nested aliases is refused)");
    }
    if (n.IsMap()) {
      std::set<std::string> seen;
      for (const auto& kv : n) {
        const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : Describe(kv.first);
        const std::string at = path.empty() ? key : path + "." + key;
        if (!seen.insert(key).second) {
          throw ConfigError(file_ + ": key '" + at + "': value '" + Describe(kv.second) +
                            "': expected each key once (repeated at line " + std::to_string(kv.first.Mark().line + 1) +
                            ")");
        }
        Walk(kv.second, at);
      }
    } else if (n.IsSequence()) {
      for (std::size_t i = 0; i < n.size(); ++i) Walk(n[i], path + "[" + std::to_string(i) + "]");
    }
  }

 private:
  const std::string& file_;
  std::size_t visited_ = 0;
};

void RejectDuplicateKeys(const YAML::Node& n, const std::string& file) { KeyWalk(file).Walk(n, ""); }

}  // namespace

ConfigNode::ConfigNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string path)
    : node_(std::move(node)),
      file_(std::move(file)),
      path_(std::move(path)),
      used_(std::make_shared<std::set<std::string>>()) {}

ConfigNode ConfigNode::LoadFile(const std::string& path) {
  // yaml-cpp opens a directory or a device as a stream and then fails inside
  // its reader with a stream error (leaking its read buffer), and a FIFO's
  // open blocks until a writer comes: refused here, by type.
  try {
    RequireRegularFile(path, "a YAML file");
  } catch (const InputFileError& e) {
    throw ConfigError(e.what());
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open file: expected a readable YAML file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": YAML syntax error: " + e.what());
  }
  if (!root.IsMap()) {
    throw ConfigError(path + ": top level: value '" + Describe(root) + "': expected a mapping");
  }
  RejectDuplicateKeys(root, path);
  return ConfigNode(root, std::make_shared<const std::string>(path), "");
}

ConfigNode ConfigNode::FromString(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": YAML syntax error: " + e.what());
  }
  if (!root.IsMap()) {
    throw ConfigError(origin + ": top level: value '" + Describe(root) + "': expected a mapping");
  }
  RejectDuplicateKeys(root, origin);
  return ConfigNode(root, std::make_shared<const std::string>(origin), "");
}

std::string ConfigNode::KeyPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

void ConfigNode::Fail(const std::string& key, const std::string& value, const std::string& expected) const {
  throw ConfigError(*file_ + ": key '" + KeyPath(key) + "': value '" + value + "': expected " + expected);
}

bool ConfigNode::Has(const std::string& key) const {
  used_->insert(key);
  const YAML::Node n = node_[key];
  return n.IsDefined() && !n.IsNull();
}

YAML::Node ConfigNode::Require(const std::string& key) const {
  used_->insert(key);
  YAML::Node n = node_[key];
  if (!n.IsDefined() || n.IsNull()) Fail(key, "<missing>", "this required key to be present");
  return n;
}

double ConfigNode::GetDouble(const std::string& key, double min, double max) const {
  const YAML::Node n = Require(key);
  double v = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
    Fail(key, Describe(n), "a finite number in " + RangeText(min, max));
  }
  if (v < min || v > max) Fail(key, Describe(n), "a number in " + RangeText(min, max));
  return v;
}

double ConfigNode::GetDoubleOr(const std::string& key, double fallback, double min, double max) const {
  return Has(key) ? GetDouble(key, min, max) : fallback;
}

int ConfigNode::GetInt(const std::string& key, int min, int max) const {
  const YAML::Node n = Require(key);
  long long v = 0;
  if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) {
    Fail(key, Describe(n), "an integer in " + RangeText(min, max));
  }
  if (v < min || v > max) Fail(key, Describe(n), "an integer in " + RangeText(min, max));
  return static_cast<int>(v);
}

int ConfigNode::GetIntOr(const std::string& key, int fallback, int min, int max) const {
  return Has(key) ? GetInt(key, min, max) : fallback;
}

bool ConfigNode::GetBool(const std::string& key) const {
  const YAML::Node n = Require(key);
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) Fail(key, Describe(n), "true or false");
  return v;
}

bool ConfigNode::GetBoolOr(const std::string& key, bool fallback) const { return Has(key) ? GetBool(key) : fallback; }

std::string ConfigNode::GetString(const std::string& key, const std::vector<std::string>& allowed) const {
  const YAML::Node n = Require(key);
  if (!n.IsScalar()) Fail(key, Describe(n), "a string");
  const std::string& v = n.Scalar();
  if (!allowed.empty()) {
    bool ok = false;
    std::string list;
    for (const auto& a : allowed) {
      ok = ok || a == v;
      list += (list.empty() ? "" : ", ") + a;
    }
    if (!ok) Fail(key, v, "one of {" + list + "}");
  }
  return v;
}

std::vector<std::string> ConfigNode::GetStringList(const std::string& key,
                                                   const std::vector<std::string>& allowed) const {
  const YAML::Node n = Require(key);
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  const std::string what = allowed.empty() ? "a non-empty list of strings" : "a non-empty list of {" + list + "}";
  if (!n.IsSequence() || n.size() == 0) Fail(key, Describe(n), what);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar()) Fail(key, Describe(n), what);
    const std::string v = n[i].Scalar();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      Fail(key + "[" + std::to_string(i) + "]", v, "one of {" + list + "}");
    }
    out.push_back(v);
  }
  return out;
}

std::string ConfigNode::GetStringOr(const std::string& key, const std::string& fallback,
                                    const std::vector<std::string>& allowed) const {
  return Has(key) ? GetString(key, allowed) : fallback;
}

Eigen::VectorXd ConfigNode::GetVectorOrScalar(const std::string& key, int size, double min, double max) const {
  if (Require(key).IsScalar()) return Eigen::VectorXd::Constant(size, GetDouble(key, min, max));
  return GetVector(key, size, min, max);
}

Eigen::VectorXd ConfigNode::GetVector(const std::string& key, int size, double min, double max) const {
  const YAML::Node n = Require(key);
  const std::string what = (size >= 0 ? "a list of " + std::to_string(size) : std::string("a list of")) +
                           " numbers in " + RangeText(min, max);
  if (!n.IsSequence() || (size >= 0 && static_cast<int>(n.size()) != size)) {
    Fail(key, Describe(n), what);
  }
  Eigen::VectorXd out(static_cast<Eigen::Index>(n.size()));
  for (std::size_t i = 0; i < n.size(); ++i) {
    double v = 0.0;
    if (!n[i].IsScalar() || !YAML::convert<double>::decode(n[i], v) || !std::isfinite(v) || v < min || v > max) {
      Fail(key, Describe(n), what);
    }
    out[static_cast<Eigen::Index>(i)] = v;
  }
  return out;
}

Eigen::VectorXd ConfigNode::GetVectorOr(const std::string& key, const Eigen::VectorXd& fallback, int size, double min,
                                        double max) const {
  return Has(key) ? GetVector(key, size, min, max) : fallback;
}

ConfigNode ConfigNode::GetChild(const std::string& key) const {
  const YAML::Node n = Require(key);
  if (!n.IsMap()) Fail(key, Describe(n), "a mapping");
  return ConfigNode(n, file_, KeyPath(key));
}

std::vector<ConfigNode> ConfigNode::GetChildList(const std::string& key, int min_size) const {
  std::vector<ConfigNode> out;
  if (!Has(key)) {
    if (min_size > 0) Fail(key, "<missing>", "a list of at least " + std::to_string(min_size) + " mappings");
    return out;
  }
  const YAML::Node n = node_[key];
  if (!n.IsSequence() || static_cast<int>(n.size()) < min_size) {
    Fail(key, Describe(n), "a list of at least " + std::to_string(min_size) + " mappings");
  }
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string item = KeyPath(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) {
      throw ConfigError(*file_ + ": key '" + item + "': value '" + Describe(n[i]) + "': expected a mapping");
    }
    out.push_back(ConfigNode(n[i], file_, item));
  }
  return out;
}

void ConfigNode::RequireKnownKeys(const std::vector<std::string>& allowed) const {
  for (const auto& kv : node_) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : Describe(kv.first);
    if (std::find(allowed.begin(), allowed.end(), k) != allowed.end()) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    throw ConfigError(*file_ + ": key '" + KeyPath(k) + "': unknown key: expected one of {" + list + "}" +
                      (path_.empty() ? "" : " in '" + path_ + "'"));
  }
}

void ConfigNode::Finish() const {
  std::string unknown;
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (used_->count(k) == 0) unknown += (unknown.empty() ? "" : ", ") + k;
  }
  if (!unknown.empty()) {
    throw ConfigError(*file_ + ": key '" + KeyPath(unknown) + "': unknown key(s): expected only the documented keys" +
                      (path_.empty() ? "" : " of '" + path_ + "'"));
  }
}

}  // namespace cdi::common
