#pragma once
/// @file
/// A scenario: duration, reference trajectory, and the prescribed external
/// forces on the arm (config/scenarios/*.yaml).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cdi/model/arm.h"
#include "cdi/model/trajectory.h"

namespace cdi::plant {

/// Time profile of a prescribed force's magnitude, in [0, 1]:
///  - step:      1 for t ≥ onset
///  - ramp:      linear from 0 at onset to 1 at onset + rise_time, then 1
///  - pulse:     1 on [onset, onset + duration), else 0
///  - half_sine: sin(π (t − onset)/duration) on [onset, onset + duration), else 0
enum class ForceProfile { kStep, kRamp, kPulse, kHalfSine };

/// The profile factor in [0, 1] at time t [s] of a force with that onset [s],
/// duration [s] (pulse, half_sine) and rise time [s] (ramp).
/// @param profile the profile's shape
/// @param onset the force's start time [s]
/// @param duration the pulse or half-sine length [s], > 0 for those profiles
/// @param rise_time the ramp's rise time [s], > 0 for a ramp
/// @param t the time [s]
/// @returns the factor [−], in [0, 1]
double ProfileMagnitude(ForceProfile profile, double onset, double duration, double rise_time, double t);

/// A planar arm's point or vector (x, y) as a spatial one (x, y, 0).
/// @param v the planar vector
/// @returns (v.x, v.y, 0)
inline Eigen::Vector3d InPlane(const Eigen::Vector2d& v) { return {v.x(), v.y(), 0.0}; }

/// A point force on one link (a planar arm's lie in its plane: z = 0).
struct ForceSpec {
  int link = 0;                           ///< 0-based link index
  Eigen::Vector3d point{0.0, 0.0, 0.0};   ///< application point in the link frame [m]
  bool body_fixed_direction = true;       ///< vector given in the link frame (else world)
  Eigen::Vector3d vector{0.0, 0.0, 0.0};  ///< full force [N]
  ForceProfile profile = ForceProfile::kStep;
  double onset = 0.0;      ///< [s]
  double duration = 0.0;   ///< pulse / half_sine length [s]
  double rise_time = 0.0;  ///< ramp rise time [s]

  /// Profile factor in [0, 1] at time t [s].
  /// @param t the time [s]
  /// @returns the factor [−], in [0, 1]
  double Magnitude(double t) const;
};

/// A compliant obstacle: a fixed wall (a half-space) with Simbody's
/// Hertz/Hunt–Crossley compliant contact. The arm touches it with every
/// collision sphere of its description (serial_chain.h), and with the
/// scenario's own sphere where it names one (`scenario_sphere`: a planar
/// arm's obstacle file does, for a planar arm file describes no sphere).
/// With appear_time > 0 the wall steps into the arm's workspace at that time
/// (a person or object entering the path): before it, it stands out of reach.
/// What a spatial arm's collision spheres hit (a planar arm: a wall only).
enum class ObstacleShape { kWall, kBall };

struct ObstacleSpec {
  int link = 0;                            ///< 0-based link of the sphere that makes the contact
  Eigen::Vector3d sphere_center{0, 0, 0};  ///< that sphere's centre, in the link frame [m]
  double sphere_radius = 0.03;             ///< that sphere's radius [m]
  /// The sphere above is the scenario's own, added to the arm's collision
  /// spheres (else it is one of them, named for the ground truth).
  bool scenario_sphere = false;
  ObstacleShape shape = ObstacleShape::kWall;
  Eigen::Vector3d wall_point{0, 0, 0};    ///< wall: a point of its surface, world [m]
  Eigen::Vector3d wall_normal{0, -1, 0};  ///< wall: outward unit normal (into free space), world
  Eigen::Vector3d ball_center{0, 0, 0};   ///< ball (spatial arms): its centre, world [m]
  double ball_radius = 0.05;              ///< ball: [m]
  double stiffness = 1e6;                 ///< Hertz modulus [Pa]
  double dissipation = 0.5;               ///< Hunt–Crossley dissipation [s/m]
  double appear_time = 0.0;               ///< in place from this time on [s]
};

struct Scenario {
  std::string name;
  /// Its vectors were read for a planar arm (two entries each, z = 0), and
  /// SaveScenario writes them so.
  bool planar = true;
  double duration = 0.0;  ///< [s]
  model::Trajectory trajectory;
  std::vector<ForceSpec> forces;
  bool has_obstacle = false;
  ObstacleSpec obstacle;
};

/// Loads a scenario for `arm`; link indices in the file are 1-based and
/// checked against the arm; points and vectors have two entries (x, y) for
/// a planar arm and three for a spatial one; a spatial arm's obstacle is a
/// wall or a ball (`shape`) that the arm's own collision spheres touch.
/// @throws ConfigError naming file, key, value and expectation
/// @param path the scenario's YAML file
/// @param arm the arm the scenario runs on (its links and planarity)
/// @returns the scenario
Scenario LoadScenario(const std::string& path, const model::Arm& arm);

/// Writes `scenario` in the format LoadScenario reads, numbers exact to the
/// last bit (a generated sweep case run by cdi-plant is the same case).
/// Written atomically (cdi/common/atomic_file.h); @throws FileError naming the path and the reason.
/// @param scenario the scenario written
/// @param path the file written (replaced if it exists)
/// @param comment written as the file's header comment
/// @param tool the program's name for the `replacing PATH` notice ("" = none)
void SaveScenario(const Scenario& scenario, const std::string& path, const std::string& comment,
                  const std::string& tool = "");

/// One active external force, evaluated: what ground truth reports.
struct AppliedForce {
  int link = 0;                            ///< 0-based
  bool from_obstacle = false;              ///< contact force (else prescribed)
  Eigen::Vector3d point_in_link{0, 0, 0};  ///< [m]
  Eigen::Vector3d point_world{0, 0, 0};    ///< [m]
  Eigen::Vector3d force_world{0, 0, 0};    ///< [N]
};

}  // namespace cdi::plant
