// Robot YAML files: every shipped robot loads with the URDF's joints, axes,
// limits and masses; the YAML's overrides land where they should; bad
// entries name file, key, value and expectation.
#include "cdi/model/robot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "cdi/common/config.h"
#include "cdi/model/arm_model.h"
#include "cdi/model/urdf.h"
#include "test_arms.h"

namespace cdi::model {

using common::ConfigError;
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Sum of <mass value> over the URDF's links not in `excluded`, by plain text
// scanning (independent of the reader).
double UrdfMass(const std::string& path, const std::vector<std::string>& excluded) {
  const std::string text = ReadText(path);
  double total = 0.0;
  for (std::size_t at = text.find("<link name=\""); at != std::string::npos; at = text.find("<link name=\"", at + 1)) {
    const std::size_t name_begin = at + 12;
    const std::string name = text.substr(name_begin, text.find('"', name_begin) - name_begin);
    const std::size_t tag_end = text.find('>', at);
    if (text[tag_end - 1] == '/') continue;  // <link name="x"/>
    const std::size_t end = text.find("</link>", at);
    const std::size_t mass = text.find("<mass value=\"", at);
    if (mass == std::string::npos || mass > end) continue;
    if (std::find(excluded.begin(), excluded.end(), name) != excluded.end()) continue;
    total += std::stod(text.substr(mass + 13));
  }
  return total;
}

double ChainMass(const SerialChain& c) {
  double m = 0.0;
  for (const ChainJoint& j : c.joints) m += LinkMassProperties(j).mass;
  return m;
}

std::string UrdfOf(const SerialChain& c) {
  const std::string key = ", URDF ";
  return c.source.substr(c.source.find(key) + key.size());
}

struct Expected {
  std::string file;
  std::vector<std::string> names;
  std::vector<Eigen::Vector3d> axes;
  std::vector<std::pair<double, double>> limits;
  std::vector<double> effort;
  std::vector<double> velocity;
  std::vector<std::string> base_links;  // welded to the world: not in the chain's mass
};

std::vector<Expected> ShippedRobots() {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  const double two_pi = 6.28318530718;
  Expected panda{
      "panda",
      {"panda_joint1", "panda_joint2", "panda_joint3", "panda_joint4", "panda_joint5", "panda_joint6", "panda_joint7"},
      {z, z, z, z, z, z, z},
      {{-2.8973, 2.8973},
       {-1.7628, 1.7628},
       {-2.8973, 2.8973},
       {-3.0718, -0.0698},
       {-2.8973, 2.8973},
       {-0.0175, 3.7525},
       {-2.8973, 2.8973}},
      {87, 87, 87, 87, 12, 12, 12},
      {2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61},
      {"panda_link0"}};
  Expected ur5{
      "ur5",
      {"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"},
      {z, y, y, y, z, y},
      {{-two_pi, two_pi},
       {-two_pi, two_pi},
       {-3.14159265359, 3.14159265359},
       {-two_pi, two_pi},
       {-two_pi, two_pi},
       {-two_pi, two_pi}},
      {150, 150, 150, 28, 28, 28},
      {3.15, 3.15, 3.15, 3.2, 3.2, 3.2},
      {"base_link", "base", "world"}};
  const double t = 6.283185307179586;
  Expected xarm{
      "xarm7",
      {"joint1", "joint2", "joint3", "joint4", "joint5", "joint6", "joint7"},
      {z, z, z, z, z, z, z},
      {{-t, t}, {-2.059, 2.0944}, {-t, t}, {-0.19198, 3.927}, {-t, t}, {-1.69297, 3.141592653589793}, {-t, t}},
      {50, 50, 30, 30, 30, 20, 20},
      {3.14, 3.14, 3.14, 3.14, 3.14, 3.14, 3.14},
      {"link_base", "world"}};
  Expected so100{"so100",
                 {"shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex", "wrist_roll"},
                 {y, x, x, x, y},
                 {{-2, 2}, {0, 3.5}, {-3.14158, 0}, {-2.5, 1.2}, {-3.14158, 3.14158}},
                 {2.9, 2.9, 2.9, 2.9, 2.9},  // the YAML's override of the URDF's 35 N·m
                 {1, 1, 1, 1, 1},
                 {"base"}};
  return {panda, ur5, xarm, so100};
}

TEST(Robots, EveryShippedRobotLoadsRigidAndFlexible) {
  for (const Expected& e : ShippedRobots()) {
    for (const std::string variant : {"", "_flexible"}) {
      const std::string file = test::SourcePath("config/robots/" + e.file + variant + ".yaml");
      SCOPED_TRACE(file);
      const SerialChain c = LoadRobot(file);
      EXPECT_EQ(c.name, e.file + variant);
      EXPECT_EQ(c.flexible, !std::string(variant).empty());
      ASSERT_EQ(c.num_joints(), static_cast<int>(e.names.size()));
      EXPECT_EQ(c.flexibility.size(), c.flexible ? e.names.size() : 0u);
      for (std::size_t i = 0; i < e.names.size(); ++i) {
        const ChainJoint& j = c.joints[i];
        EXPECT_EQ(j.name, e.names[i]);
        EXPECT_EQ(j.kind, JointKind::kRevolute);
        EXPECT_LT((j.axis - e.axes[i]).norm(), 1e-15) << j.name;
        EXPECT_EQ(j.lower, e.limits[i].first) << j.name;
        EXPECT_EQ(j.upper, e.limits[i].second) << j.name;
        EXPECT_EQ(j.effort_limit, e.effort[i]) << j.name;
        EXPECT_EQ(j.velocity_limit, e.velocity[i]) << j.name;
        EXPECT_FALSE(j.collision.empty()) << j.name << " has collision spheres";
        if (c.flexible) {
          EXPECT_GT(c.flexibility[i].stiffness, 0.0);
          EXPECT_GT(c.flexibility[i].rotor_inertia, 0.0);
        }
      }
      // Every link below the base, welded parts included, with the URDF's mass
      // (the Panda's identified inertials equal the URDF's masses).
      const std::string urdf = UrdfOf(c);
      EXPECT_TRUE(std::filesystem::is_regular_file(urdf)) << urdf;
      EXPECT_NEAR(ChainMass(c), UrdfMass(urdf, e.base_links), 1e-9) << urdf;
    }
  }
}

TEST(Robots, PandaIdentifiedFrictionToolAndHand) {
  const SerialChain c = LoadRobot(test::SourcePath("config/robots/panda.yaml"));
  // Gaz et al. 2019: coulomb = φ1/2.
  const double phi1[7] = {0.54615, 0.87224, 0.64068, 1.2794, 0.83904, 0.30301, 0.56489};
  for (int i = 0; i < 7; ++i) {
    EXPECT_NEAR(c.joints[static_cast<std::size_t>(i)].coulomb_friction, phi1[i] / 2.0, 1e-12);
    EXPECT_EQ(c.joints[static_cast<std::size_t>(i)].viscous_friction, 0.0);
  }
  EXPECT_EQ(c.coulomb_smoothing_velocity, 0.2);
  // Link 7 carries link8 (massless), the hand and both fingers.
  std::vector<std::string> names;
  for (const BodyPart& b : c.joints[6].bodies) names.push_back(b.name);
  EXPECT_EQ(names, (std::vector<std::string>{"panda_link7", "panda_link8", "panda_hand", "panda_hand_tcp",
                                             "panda_leftfinger", "panda_rightfinger"}));
  // Tool: the hand frame (0.107 m along z, −45° about z) then the YAML's 0.1034 m.
  EXPECT_LT((c.tool.translation() - Eigen::Vector3d(0.0, 0.0, 0.107 + 0.1034)).norm(), 1e-12);
  EXPECT_LT((c.tool.linear() - RotationFromRpy({0.0, 0.0, -kPi / 4})).norm(), 1e-12);
  EXPECT_NEAR(LinkMassProperties(c.joints[6]).mass, 0.735522 + 0.73 + 2 * 0.015, 1e-12);
}

// The last link's frame in the world at q: base · Π origin_i · Rot(axis_i, q_i).
Eigen::Isometry3d LastLinkPose(const SerialChain& c, const std::vector<double>& q) {
  Eigen::Isometry3d x = c.base;
  for (std::size_t i = 0; i < c.joints.size(); ++i) {
    x = x * c.joints[i].origin * Eigen::AngleAxisd(q[i], c.joints[i].axis);
  }
  return x;
}

// Franka's published kinematics (modified DH, Craig): per joint
// RotX(α)·TransX(a)·RotZ(θ)·TransZ(d), then the flange 0.107 m along z.
Eigen::Isometry3d PandaFlangeFromDh(const std::vector<double>& q) {
  const double a[7] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088};
  const double d[7] = {0.333, 0, 0.316, 0, 0.384, 0, 0};
  const double alpha[7] = {0, -kPi / 2, kPi / 2, kPi / 2, -kPi / 2, kPi / 2, kPi / 2};
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 7; ++i) {
    x = x * Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX()) * Eigen::Translation3d(a[i], 0, 0) *
        Eigen::AngleAxisd(q[static_cast<std::size_t>(i)], Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(0, 0, d[i]);
  }
  return x * Eigen::Translation3d(0, 0, 0.107);
}

TEST(Robots, PandaKinematicsMatchFrankasDhTable) {
  const SerialChain c = LoadRobot(test::SourcePath("config/robots/panda.yaml"));
  // The hand frame is the flange turned −45° about z; the TCP 0.1034 m further.
  const Eigen::Isometry3d flange_to_tcp =
      Eigen::Isometry3d(Eigen::AngleAxisd(-kPi / 4, Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(0, 0, 0.1034));
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> q;
    for (const ChainJoint& j : c.joints) q.push_back(std::uniform_real_distribution<double>(j.lower, j.upper)(rng));
    if (trial == 0) q.assign(7, 0.0);
    const Eigen::Isometry3d dh = PandaFlangeFromDh(q);
    const Eigen::Isometry3d tcp = LastLinkPose(c, q) * c.tool;
    // A chain of 8 transforms in double precision: 1e-12.
    EXPECT_LT(((dh * flange_to_tcp).matrix() - tcp.matrix()).norm(), 1e-12) << "trial " << trial;
  }
  // At q = 0 the flange is at (0.088, 0, 0.926) m, pointing down.
  const Eigen::Isometry3d home = PandaFlangeFromDh(std::vector<double>(7, 0.0));
  EXPECT_LT((home.translation() - Eigen::Vector3d(0.088, 0.0, 0.926)).norm(), 1e-12);
  EXPECT_LT((home.linear().col(2) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
}

TEST(Robots, Ur5ToolIsTheFlange) {
  const SerialChain c = LoadRobot(test::SourcePath("config/robots/ur5.yaml"));
  EXPECT_LT((c.tool.translation() - Eigen::Vector3d(0.0, 0.0823, 0.0)).norm(), 1e-12);
  EXPECT_LT((c.tool.linear() - RotationFromRpy({-1.57079632679, 0.0, 0.0})).norm(), 1e-12);
  EXPECT_EQ(c.joints[0].coulomb_friction, 1.5);
}

TEST(Robots, PlanarArmsAreChainsToo) {
  for (const std::string name : {"rigid_2link", "flexible_2link"}) {
    const std::string file = test::SourcePath("config/arms/" + name + ".yaml");
    const ArmModel arm = LoadArmModel(file);
    EXPECT_NO_THROW(ValidateSerialChain(ToSerialChain(arm))) << name;
    const SerialChain c = LoadRobot(file);
    EXPECT_EQ(c.num_joints(), arm.num_joints());
    EXPECT_EQ(c.flexible, arm.flexible);
    EXPECT_EQ(c.joints[1].bodies[0].inertia.mass, arm.links[1].mass);
    EXPECT_EQ(c.source, file);
  }
}

// ---- a toy robot in a temporary folder -------------------------------------

const char* const kToyUrdf = R"(<robot name="toy">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
  <link name="l1">
    <inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="5" velocity="3"/>
  </joint>
  <link name="l2">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="weld" type="fixed">
    <parent link="l2"/><child link="l2b"/>
    <origin xyz="0.2 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="l2b"/>
</robot>
)";

const char* const kToyYaml = R"(name: toy
kind: rigid
urdf: toy.urdf
tip_link: l2b
gravity: [0.0, 0.0, -9.81]
base: {xyz: [1.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.5]}
tool: {xyz: [0.0, 0.0, 0.1]}
joints:
  j1: {viscous_friction: 0.1, coulomb_friction: 0.2}
  j2: {viscous_friction: 0.3, coulomb_friction: 0.4, effort_limit: 4.0}
links:
  l2b:
    inertial: {mass: 0.5, com: [0.01, 0.0, 0.0], inertia: [0.001, 0.0, 0.0, 0.001, 0.0, 0.001]}
    collision_spheres: [{center: [0.1, 0.0, 0.0], radius: 0.05}]
)";

class RobotYaml : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "cdi_robot_yaml_" + ::testing::UnitTest::GetInstance()->current_test_info()->name() +
           "/";
    std::filesystem::create_directories(dir_);
    Write("toy.urdf", kToyUrdf);
  }
  std::string Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ + name) << text;
    return dir_ + name;
  }
  std::string ErrorOf(const std::string& path) {
    try {
      LoadRobot(path);
    } catch (const ConfigError& e) {
      return e.what();
    } catch (const std::exception& e) {
      return std::string("other exception: ") + e.what();
    }
    return "";
  }
  std::string Yaml(const std::string& from, const std::string& to) {
    std::string text = kToyYaml;
    const auto pos = text.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    return text.replace(pos, from.size(), to);
  }
  std::string dir_;
};

TEST_F(RobotYaml, OverridesLandInTheChain) {
  const SerialChain c = LoadRobot(Write("toy.yaml", kToyYaml));
  ASSERT_EQ(c.num_joints(), 2);
  EXPECT_EQ(c.name, "toy");
  EXPECT_NE(c.source.find(dir_ + "toy.yaml"), std::string::npos) << c.source;
  EXPECT_LT((c.base.translation() - Eigen::Vector3d(1.0, 0.0, 0.0)).norm(), 1e-15);
  EXPECT_LT((c.base.linear() - RotationFromRpy({0.0, 0.0, 0.5})).norm(), 1e-15);
  EXPECT_EQ(c.joints[0].viscous_friction, 0.1);
  EXPECT_EQ(c.joints[1].coulomb_friction, 0.4);
  EXPECT_EQ(c.joints[1].effort_limit, 4.0);
  EXPECT_EQ(c.joints[1].velocity_limit, 3.0);  // the URDF's
  // The welded l2b's inertial is the YAML's, at the weld's pose.
  ASSERT_EQ(c.joints[1].bodies.size(), 2u);
  EXPECT_EQ(c.joints[1].bodies[1].inertia.mass, 0.5);
  const MassProperties m = LinkMassProperties(c.joints[1]);
  EXPECT_NEAR(m.mass, 1.5, 1e-15);
  // l2b's COM (0.01, 0, 0) in l2b is (0.2, 0.01, 0) in l2 (rotated 90° about z).
  EXPECT_LT((m.com - Eigen::Vector3d(0.2, 0.01, 0.0) * 0.5 / 1.5).norm(), 1e-15) << m.com;
  // The sphere in l2b's frame, expressed in l2's.
  ASSERT_EQ(c.joints[1].collision.size(), 1u);
  EXPECT_LT((c.joints[1].collision[0].center - Eigen::Vector3d(0.2, 0.1, 0.0)).norm(), 1e-15);
  EXPECT_EQ(c.joints[1].collision[0].radius, 0.05);
  // Tool: l2b's frame in l2, then 0.1 m along l2b's z.
  EXPECT_LT((c.tool.translation() - Eigen::Vector3d(0.2, 0.0, 0.1)).norm(), 1e-15);
}

TEST_F(RobotYaml, ExtendsTakesEverythingAndAddsFlexibility) {
  Write("toy.yaml", kToyYaml);
  const std::string flex = Write("toy_flex.yaml", R"(extends: toy.yaml
name: toy_flex
kind: flexible
flexibility:
  j1: {rotor_inertia: 0.3, stiffness: 1.0e4, damping: 5.0, motor_viscous_friction: 0.1, motor_coulomb_friction: 0.2}
  j2: {rotor_inertia: 0.1, stiffness: 5.0e3, damping: 2.0, motor_viscous_friction: 0.05, motor_coulomb_friction: 0.1}
)");
  const SerialChain c = LoadRobot(flex);
  EXPECT_EQ(c.name, "toy_flex");
  EXPECT_TRUE(c.flexible);
  ASSERT_EQ(c.flexibility.size(), 2u);
  EXPECT_EQ(c.flexibility[1].stiffness, 5.0e3);
  EXPECT_EQ(c.joints[1].effort_limit, 4.0);  // from toy.yaml
  EXPECT_NE(c.source.find("extends " + dir_ + "toy.yaml"), std::string::npos) << c.source;
  // A flexible robot without its table.
  const std::string missing = Write("toy_flex2.yaml", "extends: toy.yaml\nname: toy_flex2\nkind: flexible\n");
  const std::string err = ErrorOf(missing);
  EXPECT_NE(err.find(missing + ": key 'flexibility'"), std::string::npos) << err;
}

TEST_F(RobotYaml, ErrorsNameFileKeyValueAndExpectation) {
  struct Case {
    std::string name, from, to;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases = {
      {"unknown_key", "kind: rigid", "kind: rigid\ncolour: red", {"key 'colour'", "unknown key"}},
      {"kind", "kind: rigid", "kind: soft", {"key 'kind'", "value 'soft'", "one of {rigid, flexible}"}},
      {"missing_joint",
       "  j2: {viscous_friction: 0.3, coulomb_friction: 0.4, effort_limit: 4.0}\n",
       "",
       {"key 'joints.j2'", "<missing>"}},
      {"unknown_joint",
       "  j1: {",
       "  j9: {viscous_friction: 0.0, coulomb_friction: 0.0}\n  j1: {",
       {"key 'joints.j9'", "unknown key"}},
      {"negative_friction",
       "coulomb_friction: 0.2",
       "coulomb_friction: -0.2",
       {"key 'joints.j1.coulomb_friction'", "value '-0.2'", "[0, 10000]"}},
      {"bad_inertia",
       "inertia: [0.001, 0.0, 0.0, 0.001, 0.0, 0.001]",
       "inertia: [0.001, 0.0, 0.0, 0.001, 0.0, 0.01]",
       {"key 'links.l2b.inertial.inertia'", "triangle inequality"}},
      {"unknown_link",
       "links:\n",
       "links:\n  l7: {collision_spheres: [{center: [0, 0, 0], radius: 0.1}]}\n",
       {"key 'links.l7'", "unknown key"}},
      {"radius", "radius: 0.05", "radius: 0", {"key 'links.l2b.collision_spheres[0].radius'", "value '0'"}},
      {"missing_urdf",
       "urdf: toy.urdf",
       "urdf: nothere.urdf",
       {"key 'urdf'", "value 'nothere.urdf'", "looked for " + std::string("")}},
      {"gravity", "gravity: [0.0, 0.0, -9.81]", "gravity: [0.0, -9.81]", {"key 'gravity'", "a list of 3 numbers"}},
      {"locked_twice",
       "tip_link: l2b",
       "tip_link: l2b\nlocked_joints:\n  - {joint: j2, position: 0}\n  - {joint: j2, position: 1}",
       {"key 'locked_joints[1].joint'", "value 'j2'", "each joint locked once"}},
      // A misspelt key is named as unknown, with the keys expected, rather
      // than as the required key it misses.
      {"misspelt_key",
       "tip_link: l2b",
       "tip_lnk: l2b",
       {"key 'tip_lnk': unknown key: expected one of {name, kind, urdf, extends, root_link, tip_link,"}},
      {"misspelt_joint_key",
       "coulomb_friction: 0.2",
       "coulomb_frction: 0.2",
       {"key 'joints.j1.coulomb_frction': unknown key: expected one of {viscous_friction, coulomb_friction,"}},
      {"zero_velocity_limit",
       "effort_limit: 4.0}",
       "effort_limit: 4.0, velocity_limit: 0}",
       {"key 'joints.j2.velocity_limit'", "value '0'", "a velocity limit > 0"}},
      {"package_escape",
       "urdf: toy.urdf",
       "urdf: package://toy_description/../../toy.urdf",
       {"key 'urdf'", "value 'package://toy_description/../../toy.urdf'", "without '..' components"}},
      {"package_absolute", "urdf: toy.urdf", "urdf: package:///etc/toy.urdf", {"key 'urdf'", "not absolute"}},
  };
  for (const Case& c : cases) {
    const std::string path = Write(c.name + ".yaml", Yaml(c.from, c.to));
    const std::string err = ErrorOf(path);
    EXPECT_EQ(err.rfind(path + ": ", 0), 0u) << c.name << ": " << err;
    for (const std::string& s : c.expect)
      EXPECT_NE(err.find(s), std::string::npos) << c.name << ": " << s << "\n" << err;
  }
}

TEST_F(RobotYaml, ExtendsLoopIsRefused) {
  const std::string a = Write("a.yaml", "extends: b.yaml\nname: a\n");
  Write("b.yaml", "extends: a.yaml\nname: b\n");
  const std::string err = ErrorOf(a);
  EXPECT_NE(err.find("key 'extends'"), std::string::npos) << err;
  EXPECT_NE(err.find("loop"), std::string::npos) << err;
}

// docs/guides/own-robot.md: chains of up to 8 files. Eight are read; a ninth
// is refused naming the key and the file it would have read.
TEST_F(RobotYaml, ExtendsChainsHoldAtMostEightFiles) {
  Write("chain0.yaml", kToyYaml);
  for (int k = 1; k <= 8; ++k) {
    Write("chain" + std::to_string(k) + ".yaml", "extends: chain" + std::to_string(k - 1) + ".yaml\n");
  }
  EXPECT_EQ(LoadRobot(dir_ + "chain7.yaml").num_joints(), 2) << "8 files: chain7 .. chain0";
  const std::string err = ErrorOf(dir_ + "chain8.yaml");
  EXPECT_EQ(err.rfind(dir_ + "chain1.yaml: key 'extends': value '" + dir_ + "chain0.yaml'", 0), 0u) << err;
  EXPECT_NE(err.find("at most 8 files in a chain of 'extends'"), std::string::npos) << err;
}

TEST_F(RobotYaml, PackageUrlsSearchCdiPackagePathThenTheVenv) {
  std::filesystem::create_directories(dir_ + "share/toy_description/urdf");
  std::filesystem::copy_file(dir_ + "toy.urdf", dir_ + "share/toy_description/urdf/toy.urdf",
                             std::filesystem::copy_options::overwrite_existing);
  const std::string yaml = Write("pkg.yaml", Yaml("urdf: toy.urdf", "urdf: package://toy_description/urdf/toy.urdf"));
  const char* old = std::getenv("CDI_PACKAGE_PATH");
  const std::string saved = old != nullptr ? old : "";
  ::setenv("CDI_PACKAGE_PATH", (dir_ + "elsewhere:" + dir_ + "share").c_str(), 1);
  EXPECT_EQ(LoadRobot(yaml).num_joints(), 2);
  const std::vector<std::string> search = PackageSearchPath();
  ASSERT_GE(search.size(), 2u);
  EXPECT_EQ(search[0], dir_ + "elsewhere");
  EXPECT_EQ(search[1], dir_ + "share");
  // Not found: every place searched is listed.
  ::setenv("CDI_PACKAGE_PATH", (dir_ + "elsewhere").c_str(), 1);
  const std::string err = ErrorOf(yaml);
  EXPECT_NE(err.find(yaml + ": key 'urdf': value 'package://toy_description/urdf/toy.urdf'"), std::string::npos) << err;
  EXPECT_NE(err.find(dir_ + "elsewhere/toy_description/urdf/toy.urdf"), std::string::npos) << err;
  EXPECT_NE(err.find("cmeel.prefix/share/toy_description/urdf/toy.urdf"), std::string::npos)
      << "the venv's default is searched too: " << err;
  if (old != nullptr) {
    ::setenv("CDI_PACKAGE_PATH", saved.c_str(), 1);
  } else {
    ::unsetenv("CDI_PACKAGE_PATH");
  }
}

TEST_F(RobotYaml, UrdfErrorsComeThrough) {
  // A URDF problem names the URDF file and line.
  Write("bad.urdf", std::string(kToyUrdf).replace(std::string(kToyUrdf).find("0.5 0 0"), 7, "0.5 0"));
  const std::string bad = Write("bad.yaml", Yaml("urdf: toy.urdf", "urdf: bad.urdf"));
  try {
    LoadRobot(bad);
    ADD_FAILURE() << "bad URDF accepted";
  } catch (const UrdfError& e) {
    const std::string err = e.what();
    EXPECT_NE(err.find(dir_ + "bad.urdf:13: <joint name=\"j2\">/<origin>: attribute 'xyz'"), std::string::npos) << err;
  }
  // A bad option the YAML gave is reported under the YAML's key.
  const std::string tip = Write("tip.yaml", Yaml("tip_link: l2b", "tip_link: l9"));
  std::string err = ErrorOf(tip);
  EXPECT_EQ(err.rfind(tip + ": key 'tip_link': value 'l9': expected the name of a <link>", 0), 0u) << err;
  EXPECT_NE(err.find(dir_ + "toy.urdf"), std::string::npos) << err;
  const std::string lock =
      Write("lock.yaml", Yaml("tip_link: l2b", "tip_link: l2b\nlocked_joints: [{joint: weld, position: 0}]"));
  err = ErrorOf(lock);
  EXPECT_EQ(err.rfind(lock + ": key 'locked_joints': value 'weld'", 0), 0u) << err;
  EXPECT_NE(err.find("is fixed"), std::string::npos) << err;
}

}  // namespace
}  // namespace cdi::model
