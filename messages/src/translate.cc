#include "cdi/messages/translate.h"

#include <cmath>

#include "cdi/model/arm_dynamics.h"

namespace cdi::messages {

using model::Arm;
using model::JointVector;
using model::kMaxJoints;
using model::MeasuredState;
using plant::AppliedForce;
using plant::ArmPlant;
using plant::PlantState;
namespace {

bool AllFinite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

void Assign(const JointVector& v, std::vector<double>* out) { out->assign(v.data(), v.data() + v.size()); }

JointVector FromStd(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// One variable-length array count of an LCM encoding: an int32 (big
// endian) at `offset` bytes from the start (the 8-byte fingerprint
// included), followed by arrays that take `bytes_per_count` bytes per unit
// of the count, of which `joints` says whether it counts joints.
struct ArrayCount {
  std::uint32_t offset;
  std::uint32_t bytes_per_count;
  bool joints;
};

// Reads the count at `c.offset`; *end is the offset just past its arrays.
Rejection CheckCount(const ArrayCount& c, const std::uint8_t* data, std::uint32_t size, std::uint64_t* end) {
  if (std::uint64_t{c.offset} + 4 > size) return Rejection::kDecode;
  const std::uint32_t raw = (std::uint32_t{data[c.offset]} << 24) | (std::uint32_t{data[c.offset + 1]} << 16) |
                            (std::uint32_t{data[c.offset + 2]} << 8) | std::uint32_t{data[c.offset + 3]};
  const auto count = static_cast<std::int32_t>(raw);
  if (count < 0) return Rejection::kDecode;
  *end = std::uint64_t{c.offset} + 4 + std::uint64_t{c.bytes_per_count} * static_cast<std::uint64_t>(count);
  if (*end > size) return Rejection::kDecode;
  if (c.joints && count > kMaxJoints) return Rejection::kSize;
  return Rejection::kNone;
}

// One string of an LCM encoding: an int32 length (big endian, the
// terminating NUL included, so at least 1) at `offset`, then that many
// bytes; *end is the offset just past them. LCM's generated decoder
// computes `length - 1` before it looks at the length, which overflows for
// INT32_MIN, and hands std::string a length of SIZE_MAX for 0.
Rejection CheckStringLength(std::uint32_t offset, const std::uint8_t* data, std::uint32_t size, std::uint64_t* end) {
  return CheckCount({offset, 1, false}, data, size, end) != Rejection::kNone || *end == std::uint64_t{offset} + 4
             ? Rejection::kDecode
             : Rejection::kNone;
}

// A message whose only arrays are sized by one joint count.
Rejection CheckJointCount(std::uint32_t offset, std::uint32_t bytes_per_joint, const std::uint8_t* data,
                          std::uint32_t size) {
  std::uint64_t end = 0;
  return CheckCount({offset, bytes_per_joint, true}, data, size, &end);
}

// Field sizes of the LCM encoding [bytes].
constexpr std::uint32_t kHash = 8, kI64 = 8, kF64 = 8, kI32 = 4, kI8 = 1, kBool = 1;
// external_force_t: link, source, point_body[3], point_world[3], force_world[3].
constexpr std::uint32_t kExternalForce = kI32 + kI8 + 9 * kF64;

}  // namespace

// The offsets follow the field order of lcmtypes/cdi/*.lcm (translate_test
// checks each against LCM's own encoding).
Rejection CheckArrayCounts(const cdi::arm_command_t&, const std::uint8_t* data, std::uint32_t size) {
  // utime, step, mode | num_joints | tau
  return CheckJointCount(kHash + 2 * kI64 + kI8, kF64, data, size);
}

Rejection CheckArrayCounts(const cdi::arm_state_t&, const std::uint8_t* data, std::uint32_t size) {
  // utime, step, sim_time, control_period, arm_kind, plant_mode | num_joints | 6 arrays
  return CheckJointCount(kHash + 2 * kI64 + 2 * kF64 + 2 * kI8, 6 * kF64, data, size);
}

Rejection CheckArrayCounts(const cdi::collision_event_t&, const std::uint8_t* data, std::uint32_t size) {
  // utime, step, sim_time, observer_kind, link | num_joints | 4 arrays (then force_estimate_world[3])
  return CheckJointCount(kHash + 2 * kI64 + kF64 + kI8 + kI32, 4 * kF64, data, size);
}

Rejection CheckArrayCounts(const cdi::ground_truth_t&, const std::uint8_t* data, std::uint32_t size) {
  // utime, step, sim_time | num_joints | 7 arrays, energy, in_contact | num_forces | forces
  std::uint64_t end = 0;
  const Rejection joints = CheckCount({kHash + 2 * kI64 + kF64, 7 * kF64, true}, data, size, &end);
  if (joints != Rejection::kNone) return joints;
  const std::uint64_t forces_at = end + kF64 + kBool;
  if (forces_at > size) return Rejection::kDecode;
  return CheckCount({static_cast<std::uint32_t>(forces_at), kExternalForce, false}, data, size, &end);
}

Rejection CheckArrayCounts(const cdi::observer_status_t&, const std::uint8_t* data, std::uint32_t size) {
  // utime, step, sim_time, observer_kind, band_mode | num_joints | 4 double arrays, outside[]
  return CheckJointCount(kHash + 2 * kI64 + kF64 + 2 * kI8, 4 * kF64 + kBool, data, size);
}

Rejection CheckArrayCounts(const cdi::reaction_status_t&, const std::uint8_t* data, std::uint32_t size) {
  // utime, step, sim_time, mode, strategy, num_switches, last_switch_time, last_from,
  // last_cause | num_joints | q_desired, qd_desired
  return CheckJointCount(kHash + 2 * kI64 + kF64 + 2 * kI8 + kI32 + kF64 + 2 * kI8, 2 * kF64, data, size);
}

Rejection CheckArrayCounts(const cdi::health_t&, const std::uint8_t* data, std::uint32_t size) {
  // utime | process | state, 25 int64 counters, insecure, fault_code | fault_text
  std::uint64_t end = 0;
  const Rejection process = CheckStringLength(kHash + kI64, data, size, &end);
  if (process != Rejection::kNone) return process;
  const std::uint64_t fault_text_at = end + kI8 + 25 * kI64 + kBool + kI32;
  if (fault_text_at > size) return Rejection::kDecode;
  return CheckStringLength(static_cast<std::uint32_t>(fault_text_at), data, size, &end);
}

Rejection CheckArrayCounts(const cdi::operator_command_t&, const std::uint8_t*, std::uint32_t) {
  return Rejection::kNone;
}

void RejectCounts::Count(Rejection r) {
  switch (r) {
    case Rejection::kNone:
      return;
    case Rejection::kDecode:
      ++decode;
      return;
    case Rejection::kSize:
      ++size;
      return;
    case Rejection::kNonFinite:
      ++nonfinite;
      return;
    case Rejection::kSequence:
      ++sequence;
      return;
    case Rejection::kChecksum:
      ++checksum;
      return;
    case Rejection::kDuplicate:
      ++duplicate;
      return;
  }
}

Rejection ReadCommand(const cdi::arm_command_t& msg, int num_joints, std::int64_t expected_step, JointVector* tau) {
  if (msg.num_joints != num_joints || static_cast<int>(msg.tau.size()) != num_joints) {
    return Rejection::kSize;
  }
  if (!AllFinite(msg.tau)) return Rejection::kNonFinite;
  if (msg.step != expected_step) return Rejection::kSequence;
  *tau = FromStd(msg.tau);
  return Rejection::kNone;
}

Rejection ReadState(const cdi::arm_state_t& msg, int num_joints, std::int64_t last_step, MeasuredState* x) {
  if (msg.num_joints != num_joints) return Rejection::kSize;
  if (!std::isfinite(msg.sim_time) || !AllFinite(msg.q) || !AllFinite(msg.qd) || !AllFinite(msg.theta) ||
      !AllFinite(msg.thetad) || !AllFinite(msg.tau_motor) || !AllFinite(msg.tau_elastic)) {
    return Rejection::kNonFinite;
  }
  if (msg.step <= last_step) return Rejection::kSequence;
  x->step = msg.step;
  x->time = msg.sim_time;
  x->q = FromStd(msg.q);
  x->qd = FromStd(msg.qd);
  x->theta = FromStd(msg.theta);
  x->thetad = FromStd(msg.thetad);
  x->tau_motor = FromStd(msg.tau_motor);
  x->tau_elastic = FromStd(msg.tau_elastic);
  return Rejection::kNone;
}

Rejection CheckResentState(const cdi::arm_state_t& msg, int num_joints, std::int64_t last_step,
                           MeasuredState* scratch) {
  if (last_step < 0 || msg.step != last_step) return Rejection::kNone;
  const Rejection r = ReadState(msg, num_joints, last_step - 1, scratch);
  return r == Rejection::kNone ? Rejection::kDuplicate : r;
}

void WriteState(const MeasuredState& x, double control_period, bool flexible, std::int8_t plant_mode,
                cdi::arm_state_t* msg) {
  msg->utime = SimUtime(x.time);
  msg->step = x.step;
  msg->sim_time = x.time;
  msg->control_period = control_period;
  msg->arm_kind = flexible ? cdi::arm_state_t::FLEXIBLE : cdi::arm_state_t::RIGID;
  msg->plant_mode = plant_mode;
  msg->num_joints = static_cast<std::int32_t>(x.q.size());
  Assign(x.q, &msg->q);
  Assign(x.qd, &msg->qd);
  Assign(x.theta, &msg->theta);
  Assign(x.thetad, &msg->thetad);
  Assign(x.tau_motor, &msg->tau_motor);
  Assign(x.tau_elastic, &msg->tau_elastic);
}

void WriteGroundTruth(const ArmPlant& plant, const Arm& arm, const std::vector<AppliedForce>& forces,
                      const JointVector& tau_ext, cdi::ground_truth_t* msg) {
  const PlantState& s = plant.state();
  msg->utime = SimUtime(s.time);
  msg->step = plant.step_index();
  msg->sim_time = s.time;
  msg->num_joints = arm.num_joints();
  Assign(s.q, &msg->q);
  Assign(s.qd, &msg->qd);
  Assign(s.theta, &msg->theta);
  Assign(s.thetad, &msg->thetad);
  Assign(plant.applied_torque(), &msg->tau_motor);
  if (arm.flexible()) {
    JointVector elastic = JointVector::Zero(arm.num_joints());  // K(θ − q), true state
    for (int i = 0; i < arm.num_joints(); ++i) elastic[i] = arm.flexibility(i).stiffness * (s.theta[i] - s.q[i]);
    Assign(elastic, &msg->tau_elastic);
  } else {
    Assign(plant.applied_torque(), &msg->tau_elastic);
  }
  Assign(tau_ext, &msg->tau_ext);
  msg->energy = plant.Energy();
  msg->in_contact = !forces.empty();
  msg->num_forces = static_cast<std::int32_t>(forces.size());
  msg->forces.resize(forces.size());
  for (std::size_t i = 0; i < forces.size(); ++i) {
    cdi::external_force_t& f = msg->forces[i];
    f.link = forces[i].link + 1;
    f.source = forces[i].from_obstacle ? cdi::external_force_t::OBSTACLE : cdi::external_force_t::SCENARIO;
    f.point_body[0] = forces[i].point_in_link.x();
    f.point_body[1] = forces[i].point_in_link.y();
    f.point_body[2] = forces[i].point_in_link.z();
    f.point_world[0] = forces[i].point_world.x();
    f.point_world[1] = forces[i].point_world.y();
    f.point_world[2] = forces[i].point_world.z();
    f.force_world[0] = forces[i].force_world.x();
    f.force_world[1] = forces[i].force_world.y();
    f.force_world[2] = forces[i].force_world.z();
  }
}

void WriteCommand(std::int64_t step, double time, std::int8_t mode, const JointVector& tau, cdi::arm_command_t* msg) {
  msg->utime = SimUtime(time);
  msg->step = step;
  msg->mode = mode;
  msg->num_joints = static_cast<std::int32_t>(tau.size());
  Assign(tau, &msg->tau);
}

std::string ArmIdentityMismatch(const cdi::arm_state_t& msg, bool flexible, int num_joints,
                                const std::string& arm_name) {
  const bool kind_ok = msg.arm_kind == (flexible ? cdi::arm_state_t::FLEXIBLE : cdi::arm_state_t::RIGID);
  if (kind_ok && msg.num_joints == num_joints) return "";
  auto kind = [](int k) {
    return k == cdi::arm_state_t::FLEXIBLE ? std::string("flexible")
           : k == cdi::arm_state_t::RIGID  ? std::string("rigid")
                                           : "unknown (arm_kind " + std::to_string(k) + ")";
  };
  return "ARM_STATE step " + std::to_string(msg.step) + " is from a " + kind(msg.arm_kind) + " arm with " +
         std::to_string(msg.num_joints) + " joints: expected the " + (flexible ? "flexible" : "rigid") + " arm '" +
         arm_name + "' with " + std::to_string(num_joints) + " joints (give the --arm the log was recorded with)";
}

}  // namespace cdi::messages
