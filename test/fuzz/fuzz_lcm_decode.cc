// A datagram with cdi's authentication trailer (messages/wire.h, auth.h),
// through the public API every process uses: the Verifier's tag check (fuzz key,
// fuzz_support.h) on the datagram as received on its channel, then Decode of
// the encoding it accepted; and DecodeRecorded on the whole datagram as a
// log reader sees it (cdi-calibrate without --key-file), then ReadState /
// ReadCommand / CheckResentState / ArmIdentityMismatch for the arm the first
// byte names. The first byte: bits 0-2 the message type, bits 3-6 the
// receiving arm's joint count (1 + value % 7: 1..7 joints, as many as
// kMaxJoints), bit 7 the arm's kind (flexible); the rest is the datagram.
#include <cstddef>
#include <cstdint>
#include <string>

#include "cdi/collision_event_t.hpp"
#include "cdi/health_t.hpp"
#include "cdi/messages/auth.h"
#include "cdi/messages/translate.h"
#include "cdi/observer_status_t.hpp"
#include "cdi/operator_command_t.hpp"
#include "cdi/reaction_status_t.hpp"
#include "fuzz_support.h"

namespace {
// What every receiver does first: the tag, sender and permission check
// (Authentic: freshness left out, so that an input's outcome does not depend
// on the inputs before it); only an accepted datagram's encoding is decoded.
template <typename T>
cdi::messages::Rejection Receive(const std::string& channel, const std::uint8_t* d, std::uint32_t n, T* msg) {
  static cdi::messages::Verifier verifier(cdi::fuzz::Keys(), cdi::messages::Permissions::Defaults(), "", false);
  std::size_t payload = 0;
  cdi::messages::TrailerFields fields;
  if (verifier.Authentic(channel, d, n, &fields, &payload) != cdi::messages::AuthResult::kAccepted) {
    return cdi::messages::Rejection::kChecksum;
  }
  return cdi::messages::Decode(d, static_cast<std::uint32_t>(payload), msg);
}
// Both paths; kNone if either decoded.
template <typename T>
cdi::messages::Rejection Both(const std::string& channel, const std::uint8_t* d, std::uint32_t n, T* msg) {
  const cdi::messages::Rejection live = Receive(channel, d, n, msg);
  if (live == cdi::messages::Rejection::kNone) return live;
  return cdi::messages::DecodeRecorded(d, n, msg);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t pick = data[0];
  const int joints = 1 + ((pick >> 3) & 15) % 7;
  const bool flexible = (pick & 128) != 0;
  const std::uint8_t* d = data + 1;
  const auto n = static_cast<std::uint32_t>(size - 1);
  switch (pick % 8) {
    case 0: {
      cdi::arm_state_t m{};
      if (Both("ARM_STATE", d, n, &m) == cdi::messages::Rejection::kNone) {
        cdi::model::MeasuredState x;
        cdi::messages::ReadState(m, joints, -1, &x);
        cdi::messages::CheckResentState(m, joints, m.step, &x);
        (void)cdi::messages::ArmIdentityMismatch(m, flexible, joints, "fuzz_arm");
      }
      break;
    }
    case 1: {
      cdi::arm_command_t m{};
      if (Both("ARM_COMMAND", d, n, &m) == cdi::messages::Rejection::kNone) {
        cdi::model::JointVector tau;
        cdi::messages::ReadCommand(m, joints, m.step, &tau);
      }
      break;
    }
    case 2: {
      cdi::ground_truth_t m{};
      Both("GROUND_TRUTH", d, n, &m);
      break;
    }
    case 3: {
      cdi::observer_status_t m{};
      Both("OBSERVER_STATUS_fuzz", d, n, &m);
      break;
    }
    case 4: {
      cdi::collision_event_t m{};
      Both("COLLISION_EVENT_fuzz", d, n, &m);
      break;
    }
    case 5: {
      cdi::reaction_status_t m{};
      Both("REACTION_STATUS", d, n, &m);
      break;
    }
    case 6: {
      cdi::health_t m{};
      Both("HEALTH", d, n, &m);
      break;
    }
    default: {
      cdi::operator_command_t m{};
      Both("OPERATOR", d, n, &m);
      break;
    }
  }
  return 0;
}
