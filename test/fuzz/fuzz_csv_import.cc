// cdi-import's CSV reader, in process: cdi::recording's ImportCsv (header
// and row validation, the units, the sample times, the torque from motor
// currents, the encode/decode round trip of every state, the log writer) on
// the input, without the command line and the arm's files per input.
// The first byte picks the arm and the options, the rest is the CSV:
//   bits 0-1  the arm: the planar rigid and flexible arms (config/arms/), the
//             rigid UR5 (6 joints) or the flexible Panda (7 joints,
//             config/robots/), each loaded once
//   bit 2     torque from motor currents given (as cdi-import's
//             --torque-constant and --gear-ratio): i1..in columns are read
//   bit 3     with bit 2: one value per joint, else one for every joint
//   bit 4     no force link and point (a force column is refused)
//   bit 5     ignore the column "note" (--ignore-column note)
//   bit 6     the CSV's own nominal rate (else a given rate of 1000 Hz)
// The log is written unsigned (cdi-import --insecure) to a tmpfs. Every
// refusal is an exception; a crash, leak or sanitizer report is a bug.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>

#include "cdi/model/arm.h"
#include "cdi/recording/csv_import.h"
#include "fuzz_support.h"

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
  cdi::recording::ImportOptions import;
  if ((options & 4) != 0) {  // gear ratio N · torque constant KT per joint [N·m/A]
    cdi::model::JointVector kt = cdi::model::JointVector::Constant(n, 0.1);
    cdi::model::JointVector ratio = cdi::model::JointVector::Constant(n, 100.0);
    if ((options & 8) != 0) {
      for (int i = 0; i < n; ++i) {
        kt[i] = 0.05 * (i + 1);
        ratio[i] = 50.0 + 10.0 * i;
      }
    }
    import.torque_per_ampere = ratio.cwiseProduct(kt);
  }
  if ((options & 16) != 0) import.force.unknown = "has a force: expected --force-link and --force-point";
  import.force.link = n - 1;
  import.force.point = Eigen::Vector3d(0.1, 0.0, arm.is_planar() ? 0.0 : 0.05);
  import.force.contact_threshold = 0.5;
  if ((options & 32) != 0) import.ignore_columns.insert("note");
  import.rate = (options & 64) != 0 ? 0.0 : 1000.0;  // 0: the CSV's own rate
  try {
    cdi::recording::ImportCsv(csv, arm, import, cdi::recording::LogOutput{out, "", nullptr, ""});
  } catch (const std::exception& e) {
    if (cdi::fuzz::Verbose()) std::fprintf(stderr, "refused: %s\n", e.what());
  }
  std::remove(out.c_str());
  return 0;
}
