// cdi-import's CSV reader, in process: the app's own main() (compiled into
// this target as cdi_import_main) on the input as the CSV, writing to a
// tmpfs, unsigned (--insecure: no key file to read per input). Every
// refusal is exit 1; a crash, leak or sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "fuzz_support.h"

int cdi_import_main(int argc, char** argv);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static cdi::fuzz::MemFile file("cdi-fuzz-csv");
  static const std::string arm = std::string(CDI_SOURCE_DIR) + "/config/arms/rigid_2link.yaml";
  static const std::string out = "/dev/shm/cdi-fuzz-import-" + std::to_string(getpid()) + ".lcm";
  std::string csv = file.Set(data, size);
  std::string a0 = "cdi-import", a2 = "--arm", a4 = "--out", a6 = "--force-link", a7 = "1", a8 = "--force-point",
              a9 = "0.5", a10 = "0", a11 = "--insecure";
  std::string arm_copy = arm, out_copy = out;
  char* argv[] = {a0.data(), csv.data(), a2.data(), arm_copy.data(), a4.data(), out_copy.data(),
                  a6.data(), a7.data(),  a8.data(), a9.data(),       a10.data(),     a11.data(), nullptr};
  cdi_import_main(12, argv);
  std::remove(out.c_str());
  return 0;
}
