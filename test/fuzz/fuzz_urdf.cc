// The URDF reader: parse arbitrary text as a URDF and read the chain from
// its root to `tip` (the seed corpus's tip link), with the root given and
// not, and a joint locked, as LoadRobot asks it; when a chain comes out,
// build its Pinocchio model (the reader's output must pass the model's
// checks or be refused by them, never crash it).
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "cdi/model/chain_dynamics.h"
#include "cdi/model/urdf.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static cdi::fuzz::MemFile file("urdf");
  const std::string& path = file.Set(data, size);
  cdi::model::UrdfChainOptions options[3];
  options[0].tip_link = "tip";
  options[1].tip_link = "l3";
  options[1].root_link = "base";
  options[2].tip_link = "tip";
  options[2].locked_joints["j2"] = 0.1;
  for (const cdi::model::UrdfChainOptions& o : options) {
    try {
      const cdi::model::SerialChain chain = cdi::model::ChainFromUrdf(path, o);
      const cdi::model::ChainModel model(chain);
      (void)model;
    } catch (const std::exception&) {
    }
  }
  return 0;
}
