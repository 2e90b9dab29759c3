// LCM decode with cdi's wire trailer, through the public API every process
// uses (Decode, then ReadState / ReadCommand / CheckResentState): the first
// byte picks the message type, the rest is the datagram.
#include <cstddef>
#include <cstdint>

#include "cdi/collision_event_t.hpp"
#include "cdi/health_t.hpp"
#include "cdi/messages/translate.h"
#include "cdi/observer_status_t.hpp"
#include "cdi/operator_command_t.hpp"
#include "cdi/reaction_status_t.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t pick = data[0];
  const std::uint8_t* d = data + 1;
  const auto n = static_cast<std::uint32_t>(size - 1);
  switch (pick % 8) {
    case 0: {
      cdi::arm_state_t m{};
      if (cdi::Decode(d, n, &m) == cdi::Rejection::kNone) {
        cdi::MeasuredState x;
        cdi::ReadState(m, 2, -1, &x);
        cdi::CheckResentState(m, 2, m.step, &x);
        (void)cdi::ArmIdentityMismatch(m, false, 2, "rigid_2link");
      }
      break;
    }
    case 1: {
      cdi::arm_command_t m{};
      if (cdi::Decode(d, n, &m) == cdi::Rejection::kNone) {
        cdi::JointVector tau;
        cdi::ReadCommand(m, 2, m.step, &tau);
      }
      break;
    }
    case 2: {
      cdi::ground_truth_t m{};
      cdi::Decode(d, n, &m);
      break;
    }
    case 3: {
      cdi::observer_status_t m{};
      cdi::Decode(d, n, &m);
      break;
    }
    case 4: {
      cdi::collision_event_t m{};
      cdi::Decode(d, n, &m);
      break;
    }
    case 5: {
      cdi::reaction_status_t m{};
      cdi::Decode(d, n, &m);
      break;
    }
    case 6: {
      cdi::health_t m{};
      cdi::Decode(d, n, &m);
      break;
    }
    default: {
      cdi::operator_command_t m{};
      cdi::Decode(d, n, &m);
      break;
    }
  }
  return 0;
}
