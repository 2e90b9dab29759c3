// The config reader refuses a repeated key (yaml-cpp would keep the first),
// and a path that is not a regular file.
#include "cdi/common/config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace cdi::common {
namespace {

TEST(ConfigNode, RejectsDuplicateKeysNamingThePath) {
  try {
    ConfigNode::FromString("a: 1\nb:\n  c: 2\n  c: 3\n", "dup.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "dup.yaml: key 'b.c': value '3': expected each key once (repeated at line 4)");
  }
  try {
    ConfigNode::FromString("links:\n  - {mass: 1, mass: 2}\n", "seq.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'links[0].mass'"), std::string::npos) << e.what();
  }
  const ConfigNode ok = ConfigNode::FromString("a: 1\nb: {c: 2, d: 3}\n", "ok.yaml");
  EXPECT_EQ(ok.GetInt("a", 0, 9), 1);
}

// A directory or a device named as a config file is refused by name before
// yaml-cpp opens it (its reader fails there with a stream error instead).
TEST(ConfigNode, RefusesADirectoryOrADeviceNamingThePath) {
  for (const std::string& path : {std::filesystem::temp_directory_path().string(), std::string("/dev/null")}) {
    try {
      ConfigNode::LoadFile(path);
      FAIL() << "accepted " << path;
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()), path + ": not a regular file: expected a readable YAML file");
    }
  }
  try {
    ConfigNode::LoadFile("/nonexistent/cdi.yaml");
    FAIL() << "accepted a missing file";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open file"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cdi::common
