// cdi-import's CSV reader, in process: the app's own source (apps/cdi-import/
// main.cc, compiled into this file with its main() renamed), so that its
// Importer (header and row validation, the units, the torque from motor
// currents, the encode/decode round trip of every state, the log writer) runs
// on the input without the command line and the arm's files per input.
// The first byte picks the arm and the options, the rest is the CSV:
//   bits 0-1  the arm: the planar rigid and flexible arms (config/arms/), the
//             rigid UR5 (6 joints) or the flexible Panda (7 joints,
//             config/robots/), each loaded once
//   bit 2     torque from motor currents given (--torque-constant and
//             --gear-ratio): i1..in columns are read
//   bit 3     with bit 2: one value per joint, else one for every joint
//   bit 4     no --force-link / --force-point (a force column is refused)
//   bit 5     --ignore-column note
//   bit 6     --rate 100 (else 1000 Hz)
// The log is written unsigned (--insecure) to a tmpfs. Every refusal is an
// exception; a crash, leak or sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>

#include "fuzz_support.h"

#define main cdi_import_main
#include "../../apps/cdi-import/main.cc"  // NOLINT(bugprone-suspicious-include): the app's reader, unchanged
#undef main

namespace {

const cdi::model::Arm& ArmFor(int pick) {
  static const char* const kFiles[4] = {"config/arms/rigid_2link.yaml", "config/arms/flexible_2link.yaml",
                                        "config/robots/ur5.yaml", "config/robots/panda_flexible.yaml"};
  static const cdi::model::Arm arms[4] = {
      cdi::model::LoadArm(std::string(CDI_SOURCE_DIR) + "/" + kFiles[0]),
      cdi::model::LoadArm(std::string(CDI_SOURCE_DIR) + "/" + kFiles[1]),
      cdi::model::LoadArm(std::string(CDI_SOURCE_DIR) + "/" + kFiles[2]),
      cdi::model::LoadArm(std::string(CDI_SOURCE_DIR) + "/" + kFiles[3]),
  };
  return arms[pick];
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static cdi::fuzz::MemFile file("cdi-fuzz-csv");
  static const std::string out = "/dev/shm/cdi-fuzz-import-" + std::to_string(getpid()) + ".lcm";
  const std::uint8_t options = data[0];
  const cdi::model::Arm& arm = ArmFor(options & 3);
  const int n = arm.num_joints();
  const std::string& csv = file.Set(data + 1, size - 1);
  CurrentScale currents;
  if ((options & 4) != 0) {  // as main() turns --torque-constant and --gear-ratio into it
    std::vector<double> kt{0.1}, ratio{100.0};
    if ((options & 8) != 0) {
      kt.clear();
      ratio.clear();
      for (int i = 0; i < n; ++i) {
        kt.push_back(0.05 * (i + 1));
        ratio.push_back(50.0 + 10.0 * i);
      }
    }
    currents.torque_per_ampere = PerJoint(ratio, "--gear-ratio", n).cwiseProduct(PerJoint(kt, "--torque-constant", n));
    currents.given = true;
  }
  const std::string force_problem = (options & 16) != 0 ? "has a force: expected --force-link and --force-point" : "";
  const Eigen::Vector3d point(0.1, 0.0, arm.is_planar() ? 0.0 : 0.05);
  try {
    std::set<std::string> ignore;
    if ((options & 32) != 0) ignore.insert("note");
    Importer im(csv, arm, (options & 64) != 0 ? 0.0 : 1000.0, currents, ignore);  // 0: the CSV's own rate
    im.Run(out, "", n - 1, point, 0.5, force_problem, nullptr);
  } catch (const std::exception& e) {
    if (cdi::fuzz::Verbose()) std::fprintf(stderr, "refused: %s\n", e.what());
  }
  std::remove(out.c_str());
  return 0;
}
