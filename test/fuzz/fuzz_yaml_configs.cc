// Every config file reader on arbitrary text. The first byte picks the
// reader (bits 0-6, value % 12) and the arm the arm-dependent ones read for
// (bit 7: the Panda, 7 joints, config/robots/panda.yaml; else the planar
// rigid arm):
//   0 arm (LoadArmModel)          6 robot YAML with its URDF (LoadRobot)
//   1 observer                    7 sweep file (LoadSweepSpec, root: the repository)
//   2 sensor                      8 tracking controller (LoadTrackingGains)
//   3 scenario                    9 reaction (LoadReactionConfig)
//   4 threshold                  10 bus permission table (LoadPermissions)
//   5 fault plan                 11 bus key file (LoadKeyFile)
// A robot YAML is read from a directory that holds config/robots/'s files
// (links to them) as a file of its own, so that its `extends` and relative URDF paths resolve as
// for a shipped one. Any ConfigError (or other std::exception) is the
// expected refusal; a crash, leak or sanitizer report is a bug.
#include <sys/stat.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "cdi/faults/fault_plan.h"
#include "cdi/messages/auth.h"
#include "cdi/model/arm.h"
#include "cdi/model/arm_model.h"
#include "cdi/model/robot.h"
#include "cdi/observer/observer_config.h"
#include "cdi/observer/threshold.h"
#include "cdi/plant/scenario.h"
#include "cdi/plant/sensor_model.h"
#include "cdi/reaction/reaction_controller.h"
#include "cdi/reaction/tracking_controller.h"
#include "cdi/sweep/sweep_spec.h"
#include "fuzz_support.h"

namespace {

namespace fs = std::filesystem;

// A private directory (on a tmpfs where there is one) with a link to each
// file of config/robots/ and the input as `input.yaml`, a file of its own (a
// link to the memfd would not do: the check for an `extends` loop resolves
// links), and as `bus.key` (0600) for the key file reader, which refuses a
// path it cannot resolve to a file whose directories only its owner may
// write (a memfd's /proc/self/fd/N is such a path); removed at exit.
class RobotDir {
 public:
  RobotDir() {
    const fs::path base = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    dir_ = base / ("cdi-fuzz-robots-" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    for (const auto& e : fs::directory_iterator(fs::path(CDI_SOURCE_DIR) / "config" / "robots")) {
      fs::create_symlink(e.path(), dir_ / e.path().filename());
    }
    path_ = (dir_ / "input.yaml").string();
    key_path_ = (dir_ / "bus.key").string();
    fs::permissions(dir_, fs::perms::owner_all);
  }
  ~RobotDir() {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  /// Replaces the input file's content; returns its path.
  const std::string& Set(const std::uint8_t* data, std::size_t size) const {
    std::ofstream f(path_, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!f) std::abort();
    return path_;
  }
  /// Replaces the key file's content (mode 0600); returns its path.
  const std::string& SetKey(const std::uint8_t* data, std::size_t size) const {
    {
      std::ofstream f(key_path_, std::ios::binary | std::ios::trunc);
      f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
      if (!f) std::abort();
    }
    fs::permissions(key_path_, fs::perms::owner_read | fs::perms::owner_write);
    return key_path_;
  }

 private:
  fs::path dir_;
  std::string path_, key_path_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static cdi::fuzz::MemFile file("cdi-fuzz-yaml");
  static const RobotDir robots;
  static const cdi::model::Arm planar =
      cdi::model::LoadArm(std::string(CDI_SOURCE_DIR) + "/config/arms/rigid_2link.yaml");
  static const cdi::model::Arm panda = cdi::model::LoadArm(std::string(CDI_SOURCE_DIR) + "/config/robots/panda.yaml");
  const cdi::model::Arm& arm = (data[0] & 128) != 0 ? panda : planar;
  const int n = arm.num_joints();
  const int reader = (data[0] & 127) % 12;
  const std::string& path = reader == 6    ? robots.Set(data + 1, size - 1)
                            : reader == 11 ? robots.SetKey(data + 1, size - 1)
                                           : file.Set(data + 1, size - 1);
  try {
    switch (reader) {
      case 0:
        cdi::model::LoadArmModel(path);
        break;
      case 1:
        cdi::observer::LoadObserverConfig(path, n);
        break;
      case 2:
        cdi::plant::LoadSensorProfile(path);
        break;
      case 3:
        cdi::plant::LoadScenario(path, arm);
        break;
      case 4:
        cdi::observer::LoadThreshold(path, n);
        break;
      case 5:
        cdi::faults::LoadFaultPlan(path);
        break;
      case 6:
        cdi::model::LoadRobot(path);
        break;
      case 7:
        cdi::sweep::LoadSweepSpec(path, CDI_SOURCE_DIR);
        break;
      case 8:
        cdi::reaction::LoadTrackingGains(path, arm);
        break;
      case 9:
        cdi::reaction::LoadReactionConfig(path, n);
        break;
      case 10: {
        cdi::messages::BusSecurity security;
        security.permissions = path;
        cdi::messages::LoadPermissions(security);
        break;
      }
      default:
        cdi::messages::LoadKeyFile(path);
        break;
    }
  } catch (const std::exception& e) {
    if (cdi::fuzz::Verbose()) std::fprintf(stderr, "reader %d refused: %s\n", reader, e.what());
  }
  return 0;
}
