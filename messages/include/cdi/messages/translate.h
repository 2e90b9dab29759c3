#pragma once
/// @file
/// Translation between LCM messages and core types, with validation. A
/// message with the wrong joint count, a non-finite value, or a step that is
/// not the one expected is rejected (the Rejection says why) and its content
/// is never written to the output.

#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "cdi/arm_command_t.hpp"
#include "cdi/arm_state_t.hpp"
#include "cdi/collision_event_t.hpp"
#include "cdi/ground_truth_t.hpp"
#include "cdi/health_t.hpp"
#include "cdi/messages/wire.h"
#include "cdi/model/arm.h"
#include "cdi/model/measured_state.h"
#include "cdi/observer_status_t.hpp"
#include "cdi/operator_command_t.hpp"
#include "cdi/plant/arm_plant.h"
#include "cdi/plant/scenario.h"
#include "cdi/reaction_status_t.hpp"

namespace cdi::messages {

/// Why a message was not applied. kChecksum: a recorded datagram's
/// authentication trailer (auth.h) is missing. kDuplicate: a valid copy of
/// a message already handled (a re-sent datagram), recognised by its step.
/// Datagrams received live are checked by LcmNode before any handler sees
/// them (AuthCounts).
enum class Rejection { kNone, kDecode, kSize, kNonFinite, kSequence, kChecksum, kDuplicate };

/// Counters of rejected input, as published in cdi.health_t.
struct RejectCounts {
  std::int64_t decode = 0, size = 0, nonfinite = 0, sequence = 0, checksum = 0, duplicate = 0;
  /// @param r the rejection counted (kNone counts nothing)
  void Count(Rejection r);
  /// Messages refused as bad (duplicates are not bad: they are counted apart).
  std::int64_t total() const { return decode + size + nonfinite + sequence + checksum; }
};

/// Checks the array counts an encoding of a message declares
/// (`data[0, size)`, fingerprint first, as LCM encodes it) before LCM's
/// generated decoder sizes its vectors by them (it allocates a count's
/// elements before it reads them, so a count of 10⁹ in a 100-byte datagram
/// would take gigabytes).
/// @returns kDecode if a count is negative or its arrays need more bytes
///   than the encoding holds (or the encoding ends before the count), kSize
///   if a joint count exceeds kMaxJoints, else kNone. One overload per
///   message type; a type without variable-length arrays has none to check.
/// @param data the encoding, fingerprint first; not null
/// @param size the number of bytes of `data`
Rejection CheckArrayCounts(const cdi::arm_command_t&, const std::uint8_t* data, std::uint32_t size);
/// @copydoc CheckArrayCounts(const cdi::arm_command_t&, const std::uint8_t*, std::uint32_t)
Rejection CheckArrayCounts(const cdi::arm_state_t&, const std::uint8_t* data, std::uint32_t size);
/// @copydoc CheckArrayCounts(const cdi::arm_command_t&, const std::uint8_t*, std::uint32_t)
Rejection CheckArrayCounts(const cdi::collision_event_t&, const std::uint8_t* data, std::uint32_t size);
/// @copydoc CheckArrayCounts(const cdi::arm_command_t&, const std::uint8_t*, std::uint32_t)
Rejection CheckArrayCounts(const cdi::ground_truth_t&, const std::uint8_t* data, std::uint32_t size);
/// @copydoc CheckArrayCounts(const cdi::arm_command_t&, const std::uint8_t*, std::uint32_t)
Rejection CheckArrayCounts(const cdi::observer_status_t&, const std::uint8_t* data, std::uint32_t size);
/// @copydoc CheckArrayCounts(const cdi::arm_command_t&, const std::uint8_t*, std::uint32_t)
Rejection CheckArrayCounts(const cdi::reaction_status_t&, const std::uint8_t* data, std::uint32_t size);
/// @copydoc CheckArrayCounts(const cdi::arm_command_t&, const std::uint8_t*, std::uint32_t)
Rejection CheckArrayCounts(const cdi::health_t&, const std::uint8_t* data, std::uint32_t size);
/// @copydoc CheckArrayCounts(const cdi::arm_command_t&, const std::uint8_t*, std::uint32_t)
Rejection CheckArrayCounts(const cdi::operator_command_t&, const std::uint8_t* data, std::uint32_t size);

/// Decodes `data[0, size)` into `msg`: kDecode unless it is exactly one T.
/// LcmNode hands its handlers the encoding alone (the trailer checked and
/// left out). Its array counts are checked first (CheckArrayCounts: a count
/// the datagram cannot hold is kDecode, a joint count above kMaxJoints
/// kSize), so decoding takes memory in proportion to the datagram. LCM's
/// generated decoders throw on some malformed input (a string length of 0
/// makes std::string::assign throw std::length_error): that is kDecode too,
/// never an exception out of a handler.
/// @param data the LCM encoding alone (no trailer); not null
/// @param size the number of bytes of `data`
/// @param msg written: the message (content unspecified unless kNone); not null
/// @returns kNone, kDecode or kSize
template <typename T>
Rejection Decode(const void* data, std::uint32_t size, T* msg) {
  const Rejection counts = CheckArrayCounts(*msg, static_cast<const std::uint8_t*>(data), size);
  if (counts != Rejection::kNone) return counts;
  const int n = static_cast<int>(size);
  try {
    return msg->decode(data, 0, n) != n ? Rejection::kDecode : Rejection::kNone;
  } catch (const std::exception&) {
    return Rejection::kDecode;
  }
}

/// Decodes a recorded datagram (an LCM encoding and its trailer, as in a
/// log) into `msg`: kChecksum unless it ends in a trailer, kDecode unless
/// the bytes before it are exactly one T. The tag is not checked here
/// (CheckLogFile with the key does).
/// @param data the encoding followed by its trailer; not null
/// @param size the number of bytes of `data`, trailer included
/// @param msg written: the message (content unspecified unless kNone); not null
/// @returns kNone, kChecksum, kDecode or kSize
template <typename T>
Rejection DecodeRecorded(const void* data, std::uint32_t size, T* msg) {
  if (size < kTrailerBytes || !HasTrailer(static_cast<const std::uint8_t*>(data), size)) return Rejection::kChecksum;
  return Decode(data, static_cast<std::uint32_t>(size - kTrailerBytes), msg);
}

/// Checks a command for `num_joints` joints answering `expected_step`;
/// on success copies the torque into `tau`.
/// @param msg the decoded command
/// @param num_joints n, the joint count expected
/// @param expected_step the step the command must answer
/// @param tau written on kNone: the motor torque [N·m | N], size n; not null
/// @returns kNone, or kSize, kNonFinite or kSequence
Rejection ReadCommand(const cdi::arm_command_t& msg, int num_joints, std::int64_t expected_step,
                      model::JointVector* tau);

/// Checks a state for `num_joints` joints whose step is > `last_step`; on
/// success fills `x`.
/// @param msg the decoded state
/// @param num_joints n, the joint count expected
/// @param last_step the step of the last state applied (−1 before any)
/// @param x written on kNone: the measured state; not null
/// @returns kNone, or kSize, kNonFinite or kSequence
Rejection ReadState(const cdi::arm_state_t& msg, int num_joints, std::int64_t last_step, model::MeasuredState* x);

/// A state whose step is `last_step` again (the plant re-sends one whose
/// command is overdue): kDuplicate if it is valid in every other respect,
/// else why it is not (it is then rejected as such); kNone if its step is
/// another one. `scratch` receives it and is never to be applied.
/// @param msg the decoded state
/// @param num_joints n, the joint count expected
/// @param last_step the step of the last state applied
/// @param scratch written: the state, never to be applied; not null
/// @returns kDuplicate, kNone, or why the re-sent state is invalid
Rejection CheckResentState(const cdi::arm_state_t& msg, int num_joints, std::int64_t last_step,
                           model::MeasuredState* scratch);

/// The identity a recorded state carries (its arm's kind and joint count)
/// against the arm a replay or a calibration is configured for.
/// @returns "" if they match, else what was expected and what was found, e.g.
///   "ARM_STATE step 0 is from a flexible arm with 2 joints: expected the rigid arm 'rigid_2link' with 2 joints"
/// @param msg a recorded state
/// @param flexible true if the configured arm is flexible
/// @param num_joints the configured arm's joint count
/// @param arm_name the configured arm's name (in the text)
std::string ArmIdentityMismatch(const cdi::arm_state_t& msg, bool flexible, int num_joints,
                                const std::string& arm_name);

/// Fills an arm_state_t (reusing its vectors' capacity).
/// @param x the measured sample
/// @param control_period the plant's control period [s]
/// @param flexible true for a flexible arm (motor encoders sent)
/// @param plant_mode the plant's mode (arm_state_t's constant)
/// @param msg written: the message; not null
void WriteState(const model::MeasuredState& x, double control_period, bool flexible, std::int8_t plant_mode,
                cdi::arm_state_t* msg);

/// Fills a ground_truth_t from the plant's true state (`arm` is the plant's arm).
/// @param plant the plant (its true state and applied torque)
/// @param arm the plant's arm
/// @param forces the active external forces, evaluated
/// @param tau_ext the true external joint torque [N·m], size n
/// @param msg written: the message; not null
void WriteGroundTruth(const plant::ArmPlant& plant, const model::Arm& arm,
                      const std::vector<plant::AppliedForce>& forces, const model::JointVector& tau_ext,
                      cdi::ground_truth_t* msg);

/// Fills an arm_command_t (reusing its vector's capacity).
/// @param step the step of the state it answers
/// @param time the simulation time of that state [s]
/// @param mode the reaction mode (ReactionMode's value)
/// @param tau the motor torque [N·m | N], size n
/// @param msg written: the message; not null
void WriteCommand(std::int64_t step, double time, std::int8_t mode, const model::JointVector& tau,
                  cdi::arm_command_t* msg);

/// Simulation time in LCM utime units [µs].
/// @param t simulation time [s], ≥ 0
/// @returns t in µs, rounded to nearest
inline std::int64_t SimUtime(double t) { return static_cast<std::int64_t>(t * 1e6 + 0.5); }

}  // namespace cdi::messages
