// The URDF reader: a small URDF with known transforms gives the expected
// chain; every malformed input gives an error naming file, line, element,
// attribute, value and expectation.
#include "cdi/model/urdf.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>

#include "test_files.h"

namespace cdi::model {
namespace {

constexpr double kPi = 3.14159265358979323846;

// 1-based line of the first occurrence of `needle`.
int LineOf(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  int line = 1;
  for (std::size_t i = 0; i < pos && i < text.size(); ++i) line += text[i] == '\n' ? 1 : 0;
  return line;
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return pos == std::string::npos ? text : text.replace(pos, from.size(), to);
}

// Explicit elementary rotations, independent of Eigen::AngleAxis.
Eigen::Matrix3d Rx(double a) {
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return r;
}
Eigen::Matrix3d Ry(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}
Eigen::Matrix3d Rz(double a) {
  Eigen::Matrix3d r;
  r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}
Eigen::Isometry3d Pose(const Eigen::Vector3d& xyz, const Eigen::Matrix3d& r) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.linear() = r;
  x.translation() = xyz;
  return x;
}

// A toy arm: world -fixed- base -j1 (revolute)- l1 -j2 (prismatic)- l2 -weld
// (fixed)- l2b -j3 (continuous)- l3, with a finger (revolute, locked) and a
// massless tip frame (fixed) on l3, and a sensor link (fixed) on the base.
const char* const kToy = R"(<?xml version="1.0"?>
<robot name="toy">
  <link name="world"/>
  <joint name="mount" type="fixed">
    <parent link="world"/>
    <child link="base"/>
    <origin xyz="0.1 0 0.2" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="base">
    <inertial>
      <mass value="3"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <joint name="sensor_mount" type="fixed">
    <parent link="base"/>
    <child link="sensor"/>
  </joint>
  <link name="sensor">
    <inertial>
      <mass value="0.7"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.3" rpy="0.1 0.2 0.3"/>
    <axis xyz="0 0 2"/>
    <limit lower="-1" upper="1.5" effort="10" velocity="2"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0.01 0.02 0.03" rpy="0.4 -0.5 0.6"/>
      <mass value="2"/>
      <inertia ixx="0.3" ixy="0.01" ixz="0.02" iyy="0.4" iyz="0.03" izz="0.5"/>
    </inertial>
  </link>
  <joint name="j2" type="prismatic">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0.5 0 0"/>
    <axis xyz="1 1 0"/>
    <limit lower="0" upper="0.3" effort="50" velocity="0.5"/>
  </joint>
  <link name="l2">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="weld" type="fixed">
    <parent link="l2"/>
    <child link="l2b"/>
    <origin xyz="0 0 0.1" rpy="0 1.5707963267948966 0"/>
  </joint>
  <link name="l2b">
    <inertial>
      <origin xyz="0.01 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="j3" type="continuous">
    <parent link="l2b"/>
    <child link="l3"/>
    <origin xyz="0 0.2 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="5" velocity="3"/>
  </joint>
  <link name="l3">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="finger_joint" type="revolute">
    <parent link="l3"/>
    <child link="finger"/>
    <origin xyz="0 0 0.05"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="finger">
    <inertial>
      <mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="l3"/>
    <child link="tip"/>
    <origin xyz="0 0 0.1"/>
  </joint>
  <link name="tip"/>
</robot>
)";

UrdfChainOptions ToyOptions() {
  UrdfChainOptions o;
  o.tip_link = "tip";
  o.locked_joints["finger_joint"] = 0.5;
  return o;
}

void ExpectPose(const Eigen::Isometry3d& got, const Eigen::Isometry3d& want, const std::string& what) {
  // Transforms composed from a few double-precision products: 1e-12.
  EXPECT_LT((got.matrix() - want.matrix()).norm(), 1e-12) << what << "\n got\n"
                                                          << got.matrix() << "\n want\n"
                                                          << want.matrix();
}

TEST(Urdf, RpyIsFixedAxisRollPitchYaw) {
  const Eigen::Vector3d rpy(0.3, -0.7, 1.1);
  EXPECT_LT((RotationFromRpy(rpy) - Rz(1.1) * Ry(-0.7) * Rx(0.3)).norm(), 1e-15);
  // Roll alone turns y into z: the x axis is the first, fixed one.
  EXPECT_LT((RotationFromRpy({kPi / 2, 0, 0}) * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
}

TEST(Urdf, ToyArmHasTheExpectedFrames) {
  const std::string path = test::WriteTempFile(kToy, "toy.urdf");
  const SerialChain c = ChainFromUrdf(path, ToyOptions());
  EXPECT_EQ(c.name, "toy");
  EXPECT_EQ(c.source, path);
  ASSERT_EQ(c.num_joints(), 3);
  // The fixed mount before the first moving joint moves the base only.
  ExpectPose(c.base, Pose({0.1, 0.0, 0.2}, Rz(kPi / 2)), "base");

  const ChainJoint& j1 = c.joints[0];
  EXPECT_EQ(j1.name, "j1");
  EXPECT_EQ(j1.link, "l1");
  EXPECT_EQ(j1.kind, JointKind::kRevolute);
  ExpectPose(j1.origin, Pose({0.0, 0.0, 0.3}, Rz(0.3) * Ry(0.2) * Rx(0.1)), "j1 origin");
  EXPECT_LT((j1.axis - Eigen::Vector3d::UnitZ()).norm(), 1e-15) << "axis normalised";
  EXPECT_EQ(j1.lower, -1.0);
  EXPECT_EQ(j1.upper, 1.5);
  EXPECT_EQ(j1.effort_limit, 10.0);
  EXPECT_EQ(j1.velocity_limit, 2.0);
  ASSERT_EQ(j1.bodies.size(), 1u);
  EXPECT_EQ(j1.bodies[0].name, "l1");
  ExpectPose(j1.bodies[0].pose, Eigen::Isometry3d::Identity(), "l1 pose");
  const MassProperties& m1 = j1.bodies[0].inertia;
  EXPECT_EQ(m1.mass, 2.0);
  EXPECT_LT((m1.com - Eigen::Vector3d(0.01, 0.02, 0.03)).norm(), 1e-15);
  Eigen::Matrix3d i1;
  i1 << 0.3, 0.01, 0.02, 0.01, 0.4, 0.03, 0.02, 0.03, 0.5;
  const Eigen::Matrix3d r1 = Rz(0.6) * Ry(-0.5) * Rx(0.4);
  EXPECT_LT((m1.inertia_com - r1 * i1 * r1.transpose()).norm(), 1e-14) << m1.inertia_com;
  // Rotating the inertial frame keeps the principal moments (trace).
  EXPECT_NEAR(m1.inertia_com.trace(), 1.2, 1e-14);

  const ChainJoint& j2 = c.joints[1];
  EXPECT_EQ(j2.kind, JointKind::kPrismatic);
  ExpectPose(j2.origin, Pose({0.5, 0.0, 0.0}, Eigen::Matrix3d::Identity()), "j2 origin");
  EXPECT_LT((j2.axis - Eigen::Vector3d(1, 1, 0) / std::sqrt(2.0)).norm(), 1e-15);
  EXPECT_EQ(j2.lower, 0.0);
  EXPECT_EQ(j2.upper, 0.3);
  // l2b welded into l2 with the fixed joint's pose; its COM rotates with it.
  ASSERT_EQ(j2.bodies.size(), 2u);
  EXPECT_EQ(j2.bodies[1].name, "l2b");
  const Eigen::Isometry3d weld = Pose({0.0, 0.0, 0.1}, Ry(kPi / 2));
  ExpectPose(j2.bodies[1].pose, weld, "l2b pose");
  const MassProperties link2 = LinkMassProperties(j2);
  EXPECT_NEAR(link2.mass, 1.5, 1e-15);
  // COM: (1 kg at 0 + 0.5 kg at weld·(0.01, 0, 0)) / 1.5 kg; weld·(0.01,0,0) = (0, 0, 0.09).
  EXPECT_LT((link2.com - Eigen::Vector3d(0.0, 0.0, 0.09 * 0.5 / 1.5)).norm(), 1e-15) << link2.com;

  // j3 sits on the welded link: its origin is the weld composed with its own.
  const ChainJoint& j3 = c.joints[2];
  EXPECT_EQ(j3.kind, JointKind::kRevolute);
  ExpectPose(j3.origin, weld * Pose({0.0, 0.2, 0.0}, Eigen::Matrix3d::Identity()), "j3 origin");
  EXPECT_LT(j3.lower, -1e299) << "continuous: no position limits";
  EXPECT_GT(j3.upper, 1e299);
  EXPECT_EQ(j3.effort_limit, 5.0);
  // The finger locked at 0.5 rad about x, the massless tip frame welded.
  ASSERT_EQ(j3.bodies.size(), 3u);
  EXPECT_EQ(j3.bodies[1].name, "finger");
  ExpectPose(j3.bodies[1].pose, Pose({0.0, 0.0, 0.05}, Rx(0.5)), "finger locked at 0.5 rad");
  EXPECT_EQ(j3.bodies[2].name, "tip");
  EXPECT_EQ(j3.bodies[2].inertia.mass, 0.0);
  ExpectPose(c.tool, Pose({0.0, 0.0, 0.1}, Eigen::Matrix3d::Identity()), "tool = tip frame in l3");

  // The base and the sensor welded to it are not part of the moving chain.
  double total = 0.0;
  for (const ChainJoint& j : c.joints) total += LinkMassProperties(j).mass;
  EXPECT_NEAR(total, 2.0 + 1.0 + 0.5 + 1.0 + 0.1, 1e-15);
}

TEST(Urdf, RootLinkAndLockedPathJoint) {
  const std::string path = test::WriteTempFile(kToy, "toy_root.urdf");
  UrdfChainOptions o = ToyOptions();
  o.root_link = "l1";
  o.locked_joints["j2"] = 0.2;  // a path joint welded at 0.2 m
  const SerialChain c = ChainFromUrdf(path, o);
  ASSERT_EQ(c.num_joints(), 1);
  EXPECT_EQ(c.joints[0].name, "j3");
  // j2 locked and the weld, both before the first moving joint: they move
  // the base only; j3's origin is its own.
  const Eigen::Isometry3d base = Pose({0.5, 0.0, 0.0}, Eigen::Matrix3d::Identity()) *
                                 Pose(0.2 * Eigen::Vector3d(1, 1, 0) / std::sqrt(2.0), Eigen::Matrix3d::Identity()) *
                                 Pose({0.0, 0.0, 0.1}, Ry(kPi / 2));
  ExpectPose(c.base, base, "base");
  ExpectPose(c.joints[0].origin, Pose({0.0, 0.2, 0.0}, Eigen::Matrix3d::Identity()), "j3 origin");
}

TEST(Urdf, LockedBaseSideJointsMoveTheBase) {
  const std::string path = test::WriteTempFile(kToy, "toy_base.urdf");
  UrdfChainOptions o = ToyOptions();
  o.locked_joints["j1"] = 0.25;
  const SerialChain c = ChainFromUrdf(path, o);
  ASSERT_EQ(c.num_joints(), 2);
  const Eigen::Isometry3d expected = Pose({0.1, 0.0, 0.2}, Rz(kPi / 2)) *
                                     Pose({0.0, 0.0, 0.3}, Rz(0.3) * Ry(0.2) * Rx(0.1)) *
                                     Pose(Eigen::Vector3d::Zero(), Rz(0.25));
  ExpectPose(c.base, expected, "base through the mount and j1 locked at 0.25 rad");
}

// ---- errors ---------------------------------------------------------------

struct Case {
  std::string name;
  std::string from;  // text of kToy to replace
  std::string to;
  std::string line_of;  // text (after replacement) whose line the error names
  std::vector<std::string> expect;
};

std::string ErrorOf(const std::string& path, const UrdfChainOptions& o) {
  try {
    ChainFromUrdf(path, o);
  } catch (const UrdfError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("other exception: ") + e.what();
  }
  return "";
}

TEST(UrdfErrors, NameFileLineElementAttributeValueAndExpectation) {
  const std::vector<Case> cases = {
      {"bad_number",
       R"(<origin xyz="0 0 0.3" rpy="0.1 0.2 0.3"/>)",
       R"(<origin xyz="1.0 x 2" rpy="0.1 0.2 0.3"/>)",
       "1.0 x 2",
       {R"(<joint name="j1">/<origin>)", "attribute 'xyz'", "value '1.0 x 2'", "expected 3 numbers"}},
      {"two_numbers",
       R"(<origin xyz="0 0 0.3")",
       R"(<origin xyz="0 0.3")",
       "xyz=\"0 0.3\"",
       {R"(<joint name="j1">/<origin>)", "'0 0.3'", "3 numbers"}},
      {"non_finite",
       R"(<origin xyz="0.5 0 0"/>)",
       R"(<origin xyz="0.5 nan 0"/>)",
       "nan",
       {R"(<joint name="j2">/<origin>)", "'0.5 nan 0'", "finite"}},
      {"negative_mass",
       R"(<mass value="2"/>)",
       R"(<mass value="-2"/>)",
       "-2",
       {R"(<link name="l1">/<inertial>/<mass>)", "attribute 'value'", "'-2'", "mass >= 0"}},
      {"not_psd",
       R"(ixx="0.3" ixy="0.01")",
       R"(ixx="-0.3" ixy="0.01")",
       "-0.3",
       {R"(<link name="l1">/<inertial>/<inertia>)", "ixx=-0.3", "positive semi-definite"}},
      {"triangle",
       R"(ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.004")",
       R"(ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.004")",
       "izz=\"0.004\"",
       {R"(<link name="l2b">/<inertial>/<inertia>)", "triangle inequality"}},
      {"zero_axis",
       R"(<axis xyz="0 0 2"/>)",
       R"(<axis xyz="0 0 0"/>)",
       "<axis xyz=\"0 0 0\"",
       {R"(<joint name="j1">/<axis>)", "attribute 'xyz'", "'0 0 0'", "non-zero axis"}},
      {"floating",
       R"(<joint name="j2" type="prismatic">)",
       R"(<joint name="j2" type="floating">)",
       "floating",
       {R"(<joint name="j2">)", "attribute 'type'", "'floating'", "not supported"}},
      {"planar",
       R"(<joint name="j2" type="prismatic">)",
       R"(<joint name="j2" type="planar">)",
       "planar",
       {"'planar'", "not supported"}},
      {"unknown_type",
       R"(<joint name="j2" type="prismatic">)",
       R"(<joint name="j2" type="ball">)",
       "ball",
       {"'ball'", "expected revolute, continuous, prismatic or fixed"}},
      {"unknown_link",
       R"(<parent link="l1"/>)",
       R"(<parent link="l9"/>)",
       "l9",
       {R"(<joint name="j2">/<parent>)", "attribute 'link'", "'l9'", "the name of a <link>"}},
      {"two_parents",
       R"(<child link="l2b"/>)",
       R"(<child link="l2"/>)",
       "<child link=\"l2\"/>\n    <origin xyz=\"0 0 0.1\"",
       {R"(<joint name="weld">/<child>)", "'l2'", "one parent", "'j2'"}},
      {"bad_limit",
       R"(<limit lower="0" upper="0.3")",
       R"(<limit lower="0.4" upper="0.3")",
       "lower=\"0.4\"",
       {R"(<joint name="j2">/<limit>)", "attribute 'lower'", "'0.4'", "upper limit 0.3"}},
      {"missing_mass",
       "<inertial>\n      <mass value=\"1\"/>",
       "<inertial> <!-- no mass -->",
       "<!-- no mass -->",
       {R"(<link name="l2">/<inertial>)", "<missing>", "a <mass> element"}},
      // The documented ranges (urdf.h): 1e300 kg, an origin 1e308 m away.
      {"huge_mass",
       R"(<mass value="2"/>)",
       R"(<mass value="1e300"/>)",
       "1e300",
       {R"(<link name="l1">/<inertial>/<mass>)", "attribute 'value'", "'1e300'", "a mass >= 0 and <= 10000 [kg]"}},
      {"huge_inertia",
       R"(ixx="0.3" ixy="0.01")",
       R"(ixx="1e30" ixy="0.01")",
       "1e30",
       {R"(<link name="l1">/<inertial>/<inertia>)", "attribute 'ixx'", "'1e30'", "in [-1000, 1000]"}},
      {"far_origin",
       R"(<origin xyz="0.5 0 0"/>)",
       R"(<origin xyz="1e308 0 0"/>)",
       "1e308",
       {R"(<joint name="j2">/<origin>)", "attribute 'xyz'", "'1e308 0 0'", "offsets [m] in [-100, 100]"}},
      {"huge_rpy",
       R"(<origin xyz="0 0 0.3" rpy="0.1 0.2 0.3"/>)",
       R"(<origin xyz="0 0 0.3" rpy="0.1 1e20 0.3"/>)",
       "1e20",
       {R"(<joint name="j1">/<origin>)", "attribute 'rpy'", "angles [rad] in [-10, 10]"}},
      // URDF: a revolute or prismatic joint has a <limit>.
      {"revolute_without_limit",
       R"(<limit lower="-1" upper="1.5" effort="10" velocity="2"/>)",
       "",
       R"(<joint name="j1")",
       {R"(<joint name="j1">: value '<missing>')", "a <limit> element (a revolute joint"}},
      {"prismatic_without_limit",
       R"(<limit lower="0" upper="0.3" effort="50" velocity="0.5"/>)",
       "",
       R"(<joint name="j2")",
       {R"(<joint name="j2">: value '<missing>')", "a <limit> element (a prismatic joint"}},
      {"duplicate_link",
       R"(<link name="tip"/>)",
       R"(<link name="l3"/>)",
       "<link name=\"l3\"/>",
       {R"(<link name="l3">)", "unique link name"}},
  };
  for (const Case& c : cases) {
    const std::string text = Replace(kToy, c.from, c.to);
    const std::string path = test::WriteTempFile(text, "err_" + c.name + ".urdf");
    const std::string err = ErrorOf(path, ToyOptions());
    EXPECT_NE(err.find(path + ":" + std::to_string(LineOf(text, c.line_of)) + ":"), std::string::npos)
        << c.name << ": " << err;
    for (const std::string& s : c.expect)
      EXPECT_NE(err.find(s), std::string::npos) << c.name << ": " << s << "\n" << err;
  }
}

// A URDF of `welded` links l1..l<welded> welded one below the other: from the
// base 'b' (open) or from the last one round to l1 (a loop), beside a one-joint
// arm b -j- arm. Under ctest's timeout: the reader's checks and its welding of
// the subtree off the path are linear in the links (and iterative: the subtree
// is as deep as it is long).
std::string LongWeldedUrdf(int welded, bool loop) {
  std::string s = "<robot name=\"long\">\n<link name=\"b\"/>\n";
  s += "<link name=\"arm\"><inertial><mass value=\"1\"/>"
       "<inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial></link>\n";
  s += "<joint name=\"j\" type=\"revolute\"><parent link=\"b\"/><child link=\"arm\"/><axis xyz=\"0 0 1\"/>"
       "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n";
  for (int k = 1; k <= welded; ++k) s += "<link name=\"l" + std::to_string(k) + "\"/>\n";
  for (int k = 1; k <= welded; ++k) {
    const std::string parent =
        k == 1 ? (loop ? "l" + std::to_string(welded) : std::string("b")) : "l" + std::to_string(k - 1);
    s += "<joint name=\"w" + std::to_string(k) + "\" type=\"fixed\"><parent link=\"" + parent + "\"/><child link=\"l" +
         std::to_string(k) + "\"/><origin xyz=\"0 0 0.001\"/></joint>\n";
  }
  return s + "</robot>\n";
}

TEST(UrdfBounds, AFifoIsRefusedByTypeUnopened) {
  // Opening a FIFO would wait for a writer: the test would not return.
  const std::string path = testing::TempDir() + "robot_fifo.urdf";
  ::unlink(path.c_str());
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  UrdfChainOptions options;
  options.tip_link = "tip";
  try {
    ChainFromUrdf(path, options);
    FAIL() << "accepted a FIFO";
  } catch (const UrdfError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": not a regular file (a FIFO): expected a regular file (a URDF file)");
  }
  ::unlink(path.c_str());
}

TEST(UrdfBounds, SixtyThousandWeldedLinksReadInLinearTime) {
  UrdfChainOptions o;
  o.tip_link = "arm";
  const std::string open = test::WriteTempFile(LongWeldedUrdf(60000, false), "long_open.urdf");
  const SerialChain c = ChainFromUrdf(open, o);
  EXPECT_EQ(c.num_joints(), 1);
  const std::string loop = test::WriteTempFile(LongWeldedUrdf(60000, true), "long_loop.urdf");
  const std::string err = ErrorOf(loop, o);
  EXPECT_NE(err.find(loop + ":"), std::string::npos) << err.substr(0, 300);
  EXPECT_NE(err.find("these joints form a loop"), std::string::npos) << err.substr(0, 300);
  EXPECT_LT(err.size(), 1000u) << "the loop is named by its first joints, not all 60000";
}

TEST(UrdfErrors, FileAndDocumentLevel) {
  EXPECT_NE(ErrorOf("/nonexistent/arm.urdf", ToyOptions()).find("/nonexistent/arm.urdf: cannot open file"),
            std::string::npos);
  const std::string not_xml =
      test::WriteTempFile("<robot name=\"x\">\n  <link name=\"a\">\n</robot>\n", "not_xml.urdf");
  std::string err = ErrorOf(not_xml, ToyOptions());
  EXPECT_NE(err.find(not_xml + ":"), std::string::npos) << err;
  EXPECT_NE(err.find("not well-formed XML"), std::string::npos) << err;
  const std::string no_robot = test::WriteTempFile("<?xml version=\"1.0\"?>\n<model name=\"x\"/>\n", "no_robot.urdf");
  err = ErrorOf(no_robot, ToyOptions());
  EXPECT_NE(err.find(no_robot + ":2:"), std::string::npos) << err;
  EXPECT_NE(err.find("'<model>'"), std::string::npos) << err;
  EXPECT_NE(err.find("expected a <robot> element"), std::string::npos) << err;
}

TEST(UrdfErrors, TreeShape) {
  const std::string path = test::WriteTempFile(kToy, "toy_tree.urdf");
  UrdfChainOptions o = ToyOptions();
  o.tip_link = "l9";
  std::string err = ErrorOf(path, o);
  EXPECT_NE(err.find(path + ": option 'tip_link': value 'l9': expected the name of a <link>"), std::string::npos)
      << err;
  o.tip_link = "l1";
  o.root_link = "l2";
  err = ErrorOf(path, o);
  EXPECT_NE(err.find("option 'tip_link': value 'l1'"), std::string::npos) << err;
  EXPECT_NE(err.find("below the root link 'l2'"), std::string::npos) << err;
  o = ToyOptions();
  o.locked_joints["nope"] = 0.0;
  err = ErrorOf(path, o);
  EXPECT_NE(err.find("option 'locked_joints': value 'nope': expected the name of a <joint>"), std::string::npos) << err;
  o = ToyOptions();
  o.locked_joints["finger_joint"] = 2.0;
  err = ErrorOf(path, o);
  EXPECT_NE(err.find("option 'locked_joints': value 'finger_joint: 2'"), std::string::npos) << err;
  EXPECT_NE(err.find("within the joint's limits [-1, 1]"), std::string::npos) << err;
  EXPECT_NE(err.find(R"(<joint name="finger_joint">)"), std::string::npos) << err;
  // Unlisted, its default 0 outside the limits.
  const std::string shifted = test::WriteTempFile(
      Replace(kToy, R"(<limit lower="-1" upper="1" effort="1")", R"(<limit lower="0.1" upper="1" effort="1")"),
      "toy_shifted.urdf");
  o = ToyOptions();
  o.locked_joints.clear();
  err = ErrorOf(shifted, o);
  EXPECT_NE(err.find("a locked position for joint 'finger_joint': the default 0 is outside"), std::string::npos) << err;

  // A loop: l3 is made the parent of the base (whose own parent joint goes).
  std::string loop = Replace(kToy, "<parent link=\"world\"/>", "<parent link=\"l3\"/>");
  const std::string loop_path = test::WriteTempFile(loop, "loop.urdf");
  o = ToyOptions();
  o.root_link = "world";
  err = ErrorOf(loop_path, o);
  EXPECT_NE(err.find(loop_path + ":"), std::string::npos) << err;
  EXPECT_NE(err.find("form a loop"), std::string::npos) << err;

  // A mimic joint cannot be a moving joint of the chain.
  const std::string mimic = Replace(kToy, "<limit effort=\"5\" velocity=\"3\"/>",
                                    "<limit effort=\"5\" velocity=\"3\"/>\n    <mimic joint=\"j1\"/>");
  const std::string mimic_path = test::WriteTempFile(mimic, "mimic.urdf");
  err = ErrorOf(mimic_path, ToyOptions());
  EXPECT_NE(err.find(mimic_path + ":" + std::to_string(LineOf(mimic, "<mimic")) + ":"), std::string::npos) << err;
  EXPECT_NE(err.find(R"(<joint name="j3">/<mimic>)"), std::string::npos) << err;
}

TEST(UrdfErrors, MovingLinkWithoutMassIsRefusedByValidation) {
  // l3 without <inertial>, the finger welded to it massless: l3 moves with nothing.
  std::string text = Replace(kToy,
                             "<link name=\"l3\">\n    <inertial>\n      <mass value=\"1\"/>\n      <inertia "
                             "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/>\n    "
                             "</inertial>\n  </link>",
                             "<link name=\"l3\"/>");
  text = Replace(text, "<mass value=\"0.1\"/>", "<mass value=\"0\"/>");
  const std::string path = test::WriteTempFile(text, "massless.urdf");
  try {
    ChainFromUrdf(path, ToyOptions());
    ADD_FAILURE() << "a moving link without mass was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string err = e.what();
    EXPECT_NE(err.find(path), std::string::npos) << err;
    EXPECT_NE(err.find("joint 'j3'"), std::string::npos) << err;
    EXPECT_NE(err.find("no mass"), std::string::npos) << err;
  }
}

}  // namespace
}  // namespace cdi::model
