// The config reader refuses a repeated key (yaml-cpp would keep the first),
// a path that is not a regular file, a tree of nested aliases beyond its node
// budget and, on request, a key it does not know.
#include "cdi/common/config.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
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
      const std::string kind = path == "/dev/null" ? "a character device" : "a directory";
      EXPECT_EQ(std::string(e.what()),
                path + ": not a regular file (" + kind + "): expected a regular file (a YAML file)");
    }
  }
  try {
    ConfigNode::LoadFile("/nonexistent/cdi.yaml");
    FAIL() << "accepted a missing file";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open file"), std::string::npos) << e.what();
  }
}

// A FIFO's open would block until a writer comes: refused by its type, at once.
TEST(ConfigNode, RefusesAFifoNamingThePath) {
  const std::string path = testing::TempDir() + "config_fifo.yaml";
  ::unlink(path.c_str());
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  try {
    ConfigNode::LoadFile(path);
    FAIL() << "accepted a FIFO";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": not a regular file (a FIFO): expected a regular file (a YAML file)");
  }
  ::unlink(path.c_str());
}

// `levels` anchors, each a list of `width` aliases of the one before: with 13
// levels of 9, under a kilobyte that stands for 9^13 (~2.5e12) leaves.
// yaml-cpp loads it as a DAG of 13 lists; the key walk counts each alias as
// the copy it stands for and stops at kMaxConfigNodes, naming the file and the
// key path it had reached. The test runs under ctest's timeout: an unbounded
// walk would not return.
std::string AliasBomb(int levels, int width) {
  std::string text = "a0: &a0 [";
  for (int k = 0; k < width; ++k) text += std::string(k == 0 ? "" : ",") + "x";
  text += "]\n";
  for (int l = 1; l < levels; ++l) {
    text += "a" + std::to_string(l) + ": &a" + std::to_string(l) + " [";
    for (int k = 0; k < width; ++k) text += std::string(k == 0 ? "" : ",") + "*a" + std::to_string(l - 1);
    text += "]\n";
  }
  return text;
}

TEST(ConfigNode, RefusesANestedAliasTreeBeyondTheNodeBudget) {
  const std::string text = AliasBomb(13, 9);  // 9^13 ~ 2.5e12 leaves
  for (const bool from_file : {false, true}) {
    const std::string path = testing::TempDir() + "alias_bomb.yaml";
    if (from_file) std::ofstream(path) << text;
    try {
      if (from_file) {
        ConfigNode::LoadFile(path);
      } else {
        ConfigNode::FromString(text, "bomb.yaml");
      }
      FAIL() << "accepted the alias tree";
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind((from_file ? path : std::string("bomb.yaml")) + ": key 'a", 0), 0U) << what;
      EXPECT_NE(what.find("more than " + std::to_string(kMaxConfigNodes) + " YAML nodes"), std::string::npos) << what;
    }
  }
  // Aliases within the budget are read as the copies they stand for.
  const ConfigNode small = ConfigNode::FromString("a: &a [1, 2]\nb: [*a, *a]\nc: *a\n", "small.yaml");
  EXPECT_EQ(small.GetVector("c", 2, 0.0, 9.0), Eigen::Vector2d(1.0, 2.0));
  EXPECT_NO_THROW(ConfigNode::FromString(AliasBomb(4, 9), "under_budget.yaml")) << "9^4 leaves";
}

// A key nobody expects is named as unknown, with the keys expected, before
// a required key is reported missing.
TEST(ConfigNode, RequireKnownKeysNamesTheUnknownKeyAndTheExpectedOnes) {
  const ConfigNode n = ConfigNode::FromString("name: r\ntip_lnk: hand\n", "robot.yaml");
  try {
    n.RequireKnownKeys({"name", "tip_link"});
    FAIL() << "accepted tip_lnk";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "robot.yaml: key 'tip_lnk': unknown key: expected one of {name, tip_link}");
  }
  EXPECT_NO_THROW(ConfigNode::FromString("name: r\n", "ok.yaml").RequireKnownKeys({"name", "tip_link"}));
}

}  // namespace
}  // namespace cdi::common
