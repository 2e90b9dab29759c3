#pragma once
/// @file
/// Validated reading of YAML configuration files.
///
/// Every accessor checks presence, type and range, and marks the key as used;
/// Finish() rejects keys that nobody read (typos, stale options). Every error
/// is a ConfigError whose message names the file, the key path, the value
/// found and what was expected, e.g.
///   config/arms/rigid.yaml: key 'links[1].mass': value '-2': expected a number in [1e-06, 1000]

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace cdi::common {

/// The most YAML nodes a config file may hold, each alias counted as a copy
/// of the node it names (the repository's largest file holds a few hundred):
/// a file of a few hundred bytes of nested aliases stands for 10^12 nodes,
/// and every walk of the tree is bounded by this budget instead.
inline constexpr std::size_t kMaxConfigNodes = 100000;

/// A configuration error: file, key, value and expectation are in what().
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One YAML mapping of a config file, with its key path for messages.
class ConfigNode {
 public:
  /// Loads and parses `path`.
  /// @param path the YAML file
  /// @returns its top-level mapping
  /// @throws ConfigError if it is unreadable, not a regular file (a directory, a device, a FIFO:
  ///   cdi/common/input_file.h), does not parse, is not a mapping, repeats a key or holds more than
  ///   kMaxConfigNodes nodes
  static ConfigNode LoadFile(const std::string& path);
  /// Parses YAML text (for tests); `origin` stands in for the file name.
  /// @param text the YAML text
  /// @param origin the name errors give for the text
  /// @returns its top-level mapping
  /// @throws ConfigError if the text does not parse, is not a mapping, repeats a key or holds more
  ///   than kMaxConfigNodes nodes
  static ConfigNode FromString(const std::string& text, const std::string& origin);

  /// Whether the mapping holds `key` (does not mark it used).
  /// @param key the key in this mapping
  /// @returns true if present
  bool Has(const std::string& key) const;

  /// A finite number in [min, max].
  /// @param key the key in this mapping
  /// @param min the smallest value accepted
  /// @param max the largest value accepted
  /// @returns the value
  /// @throws ConfigError naming file, key, value and expectation if the key is missing, of another
  ///   type or out of range
  double GetDouble(const std::string& key, double min, double max) const;
  /// GetDouble, or `fallback` if the key is absent.
  /// @param key the key in this mapping
  /// @param fallback the value if the key is absent
  /// @param min the smallest value accepted
  /// @param max the largest value accepted
  /// @returns the value or `fallback`
  /// @throws ConfigError naming file, key, value and expectation if the key is present but of
  ///   another type or out of range
  double GetDoubleOr(const std::string& key, double fallback, double min, double max) const;
  /// An integer in [min, max].
  /// @param key the key in this mapping
  /// @param min the smallest value accepted
  /// @param max the largest value accepted
  /// @returns the value
  /// @throws ConfigError naming file, key, value and expectation if the key is missing, of another
  ///   type or out of range
  int GetInt(const std::string& key, int min, int max) const;
  /// GetInt, or `fallback` if the key is absent.
  /// @param key the key in this mapping
  /// @param fallback the value if the key is absent
  /// @param min the smallest value accepted
  /// @param max the largest value accepted
  /// @returns the value or `fallback`
  /// @throws ConfigError naming file, key, value and expectation if the key is present but of
  ///   another type or out of range
  int GetIntOr(const std::string& key, int fallback, int min, int max) const;
  /// A boolean.
  /// @param key the key in this mapping
  /// @returns the value
  /// @throws ConfigError naming file, key, value and expectation if the key is missing or not a
  ///   boolean
  bool GetBool(const std::string& key) const;
  /// GetBool, or `fallback` if the key is absent.
  /// @param key the key in this mapping
  /// @param fallback the value if the key is absent
  /// @returns the value or `fallback`
  /// @throws ConfigError naming file, key, value and expectation if the key is present but not
  ///   a boolean
  bool GetBoolOr(const std::string& key, bool fallback) const;
  /// A string that must be one of `allowed` (any string if `allowed` is empty).
  /// @param key the key in this mapping
  /// @param allowed the values accepted; empty: any
  /// @returns the value
  /// @throws ConfigError naming file, key, value and expectation if the key is missing, of another
  ///   type or out of range
  std::string GetString(const std::string& key, const std::vector<std::string>& allowed = {}) const;
  /// GetString, or `fallback` if the key is absent.
  /// @param key the key in this mapping
  /// @param fallback the value if the key is absent
  /// @param allowed the values accepted; empty: any
  /// @returns the value or `fallback`
  /// @throws ConfigError naming file, key, value and expectation if the key is present but of
  ///   another type or out of range
  std::string GetStringOr(const std::string& key, const std::string& fallback,
                          const std::vector<std::string>& allowed = {}) const;
  /// A non-empty list of strings, each one of `allowed` (any if empty).
  /// @param key the key in this mapping
  /// @param allowed the values accepted; empty: any
  /// @returns the strings, at least one
  /// @throws ConfigError naming file, key, value and expectation if the key is missing, of another
  ///   type or out of range
  std::vector<std::string> GetStringList(const std::string& key, const std::vector<std::string>& allowed = {}) const;
  /// A list of exactly `size` numbers in [min, max] (any length if size < 0).
  /// @param key the key in this mapping
  /// @param size the number of entries required; < 0: any
  /// @param min the smallest value accepted
  /// @param max the largest value accepted
  /// @returns the numbers
  /// @throws ConfigError naming file, key, value and expectation if the key is missing, of another
  ///   type or out of range
  Eigen::VectorXd GetVector(const std::string& key, int size, double min, double max) const;
  /// A list of exactly `size` numbers in [min, max], or one number in
  /// [min, max] that stands for all `size` entries.
  /// @param key the key in this mapping
  /// @param size the number of entries, ≥ 0
  /// @param min the smallest value accepted
  /// @param max the largest value accepted
  /// @returns `size` numbers
  /// @throws ConfigError naming file, key, value and expectation if the key is missing, of another
  ///   type or out of range
  Eigen::VectorXd GetVectorOrScalar(const std::string& key, int size, double min, double max) const;
  /// GetVector, or `fallback` if the key is absent.
  /// @param key the key in this mapping
  /// @param fallback the value if the key is absent
  /// @param size the number of entries required; < 0: any
  /// @param min the smallest value accepted
  /// @param max the largest value accepted
  /// @returns the numbers or `fallback`
  /// @throws ConfigError naming file, key, value and expectation if the key is present but of
  ///   another type or out of range
  Eigen::VectorXd GetVectorOr(const std::string& key, const Eigen::VectorXd& fallback, int size, double min,
                              double max) const;

  /// A nested mapping.
  /// @param key the key in this mapping
  /// @returns the child, its key path extended by `key`
  /// @throws ConfigError naming file, key and value if the key is missing or not a mapping
  ConfigNode GetChild(const std::string& key) const;
  /// A sequence of mappings, at least `min_size` long; an absent key is an
  /// empty sequence.
  /// @param key the key in this mapping
  /// @param min_size the fewest entries accepted, ≥ 0
  /// @returns the children, each a mapping
  /// @throws ConfigError naming file, key and value if the value is not a sequence of mappings or
  ///   is shorter than `min_size`
  std::vector<ConfigNode> GetChildList(const std::string& key, int min_size = 0) const;

  /// Refuses a key of this mapping that is not in `allowed`, before any accessor reads it: a
  /// misspelt key is named as unknown, with the keys expected, rather than reported as a
  /// missing required key.
  /// @param allowed every key this mapping may hold
  /// @throws ConfigError naming the file, the first unknown key and the keys expected
  void RequireKnownKeys(const std::vector<std::string>& allowed) const;

  /// Throws ConfigError naming every key of this mapping that no accessor read.
  void Finish() const;

  /// The file this node was read from (the origin for FromString).
  const std::string& file() const { return *file_; }
  /// Key path of this node, e.g. "links[1]" ("" at the top level).
  const std::string& path() const { return path_; }
  /// Throws a ConfigError for `key` with the given value text and expectation.
  /// @param key the key, in this mapping, that is wrong
  /// @param value the value found, as text
  /// @param expected what was expected
  [[noreturn]] void Fail(const std::string& key, const std::string& value, const std::string& expected) const;

 private:
  ConfigNode(YAML::Node node, std::shared_ptr<const std::string> file, std::string path);
  YAML::Node Require(const std::string& key) const;
  std::string KeyPath(const std::string& key) const;

  YAML::Node node_;
  std::shared_ptr<const std::string> file_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> used_;
};

}  // namespace cdi::common
