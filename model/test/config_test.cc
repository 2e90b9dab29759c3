// Config errors name the file, the key, the value and what was expected.
#include "cdi/common/config.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "cdi/model/arm_model.h"
#include "test_arms.h"
#include "test_files.h"

namespace cdi::model {

using common::ConfigError;
using common::ConfigNode;
namespace {

std::string ErrorOf(const std::string& path) {
  try {
    LoadArmModel(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string ShippedArmWith(const std::string& from, const std::string& to) {
  std::ifstream in(test::SourcePath("config/arms/rigid_2link.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

TEST(ConfigErrors, OutOfRangeNamesFileKeyValueAndRange) {
  const std::string path = test::WriteTempFile(ShippedArmWith("mass: 2.0", "mass: -2.0"), "neg_mass.yaml");
  const std::string err = ErrorOf(path);
  EXPECT_NE(err.find(path), std::string::npos) << err;
  EXPECT_NE(err.find("links[0].mass"), std::string::npos) << err;
  EXPECT_NE(err.find("'-2.0'"), std::string::npos) << err;
  EXPECT_NE(err.find("expected a number in"), std::string::npos) << err;
}

TEST(ConfigErrors, UnknownKeyIsRejected) {
  const std::string err =
      ErrorOf(test::WriteTempFile(ShippedArmWith("mass: 2.0", "mass: 2.0\n    masss: 1.0"), "typo.yaml"));
  EXPECT_NE(err.find("masss"), std::string::npos) << err;
  EXPECT_NE(err.find("unknown key"), std::string::npos) << err;
}

TEST(ConfigErrors, MissingKeyIsRejected) {
  const std::string err = ErrorOf(test::WriteTempFile(ShippedArmWith("    inertia_com: 0.016\n", ""), "missing.yaml"));
  EXPECT_NE(err.find("links[1].inertia_com"), std::string::npos) << err;
  EXPECT_NE(err.find("<missing>"), std::string::npos) << err;
}

TEST(ConfigErrors, WrongTypeIsRejected) {
  const std::string err = ErrorOf(test::WriteTempFile(ShippedArmWith("length: 0.4", "length: long"), "type.yaml"));
  EXPECT_NE(err.find("links[1].length"), std::string::npos) << err;
  EXPECT_NE(err.find("'long'"), std::string::npos) << err;
}

TEST(ConfigErrors, WrongEnumListsChoices) {
  const std::string err = ErrorOf(test::WriteTempFile(ShippedArmWith("kind: rigid", "kind: soft"), "kind.yaml"));
  EXPECT_NE(err.find("one of {rigid, flexible}"), std::string::npos) << err;
}

TEST(ConfigErrors, UnreadableFileIsNamed) {
  const std::string err = ErrorOf("/nonexistent/arm.yaml");
  EXPECT_NE(err.find("/nonexistent/arm.yaml"), std::string::npos) << err;
}

TEST(ConfigErrors, WrongVectorLength) {
  const ConfigNode n = ConfigNode::FromString("g: [1, 2, 3]", "inline");
  try {
    n.GetVector("g", 2, -10, 10);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("a list of 2 numbers"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cdi::model
