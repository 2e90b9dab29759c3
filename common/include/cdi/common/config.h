#pragma once
/// @file
/// Validated reading of YAML configuration files.
///
/// Every accessor checks presence, type and range, and marks the key as used;
/// Finish() rejects keys that nobody read (typos, stale options). Every error
/// is a ConfigError whose message names the file, the key path, the value
/// found and what was expected, e.g.
///   config/arms/rigid.yaml: key 'links[1].mass': value '-2': expected a number in [1e-06, 1000]

#include <Eigen/Core>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>
#include <yaml-cpp/yaml.h>

namespace cdi {

/// A configuration error: file, key, value and expectation are in what().
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One YAML mapping of a config file, with its key path for messages.
class ConfigNode {
 public:
  /// Loads and parses `path`; throws ConfigError if unreadable or not a mapping.
  static ConfigNode LoadFile(const std::string& path);
  /// Parses YAML text (for tests); `origin` stands in for the file name.
  static ConfigNode FromString(const std::string& text, const std::string& origin);

  bool Has(const std::string& key) const;

  double GetDouble(const std::string& key, double min, double max) const;
  double GetDoubleOr(const std::string& key, double fallback, double min, double max) const;
  int GetInt(const std::string& key, int min, int max) const;
  int GetIntOr(const std::string& key, int fallback, int min, int max) const;
  bool GetBool(const std::string& key) const;
  bool GetBoolOr(const std::string& key, bool fallback) const;
  /// A string that must be one of `allowed` (any string if `allowed` is empty).
  std::string GetString(const std::string& key, const std::vector<std::string>& allowed = {}) const;
  std::string GetStringOr(const std::string& key, const std::string& fallback,
                          const std::vector<std::string>& allowed = {}) const;
  /// A non-empty list of strings, each one of `allowed` (any if empty).
  std::vector<std::string> GetStringList(const std::string& key,
                                         const std::vector<std::string>& allowed = {}) const;
  /// A list of exactly `size` numbers in [min, max] (any length if size < 0).
  Eigen::VectorXd GetVector(const std::string& key, int size, double min, double max) const;
  /// A list of exactly `size` numbers in [min, max], or one number in
  /// [min, max] that stands for all `size` entries.
  Eigen::VectorXd GetVectorOrScalar(const std::string& key, int size, double min, double max) const;
  Eigen::VectorXd GetVectorOr(const std::string& key, const Eigen::VectorXd& fallback, int size,
                              double min, double max) const;

  /// A nested mapping.
  ConfigNode GetChild(const std::string& key) const;
  /// A sequence of mappings (any length if size < 0).
  std::vector<ConfigNode> GetChildList(const std::string& key, int min_size = 0) const;

  /// Throws ConfigError naming every key of this mapping that no accessor read.
  void Finish() const;

  const std::string& file() const { return *file_; }
  /// Key path of this node, e.g. "links[1]" ("" at the top level).
  const std::string& path() const { return path_; }
  /// Throws a ConfigError for `key` with the given value text and expectation.
  [[noreturn]] void Fail(const std::string& key, const std::string& value,
                         const std::string& expected) const;

 private:
  ConfigNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string path);
  YAML::Node Require(const std::string& key) const;
  std::string KeyPath(const std::string& key) const;

  YAML::Node node_;
  std::shared_ptr<const std::string> file_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> used_;
};

}  // namespace cdi
