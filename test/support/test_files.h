#pragma once
/// @file
/// Test helpers for input files: read a shipped file, write a file (an edited
/// copy) into the test's temporary folder, replace one snippet of its text.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace cdi::test {

/// The text of a file of the source tree (`relative` to its root).
inline std::string ReadSourceFile(const std::string& relative) {
  std::ifstream f(std::string(CDI_SOURCE_DIR) + "/" + relative);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// Writes `text` as `name` in the test's temporary folder; returns its path.
inline std::string WriteTempFile(const std::string& text, const std::string& name) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

/// `text` with the first `from` replaced by `to` (a test failure if absent).
inline std::string ReplaceOnce(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

}  // namespace cdi::test
