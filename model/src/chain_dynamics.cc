#include "cdi/model/chain_dynamics.h"

#include <cmath>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/energy.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/joint/joints.hpp>
#include <pinocchio/multibody/model.hpp>
#include <stdexcept>
#include <string>

#include "cdi/model/arm_dynamics.h"

// Pinocchio's library (the wheel) is compiled for the baseline instruction
// set, and its objects are built there and destroyed here: the Eigen of this
// file must lay them out as it does (16-byte static alignment) and allocate
// as it does (std::malloc; a sanitized build needs EIGEN_MALLOC_ALREADY_ALIGNED,
// see the top-level CMakeLists.txt).
static_assert(EIGEN_MAX_STATIC_ALIGN_BYTES == 16,
              "Eigen's static alignment differs from Pinocchio's library (no -march / -mavx for cdi::model)");
static_assert(EIGEN_MALLOC_ALREADY_ALIGNED == 1,
              "Eigen would free Pinocchio's heap blocks with its hand-made allocator, not std::free");

namespace cdi::model {

struct ChainModel::Impl {
  SerialChain chain;
  pinocchio::Model model;
};

struct ChainData::Impl {
  explicit Impl(const pinocchio::Model& model)
      : data(model), q(model.nq), v(model.nv), a(model.nv), tau(model.nv), jacobian(6, model.nv) {
    q.setZero();
    v.setZero();
    a.setZero();
    tau.setZero();
    jacobian.setZero();
  }
  pinocchio::Data data;
  // Inputs copied here (VectorXd, sized once) so that Pinocchio's
  // precompiled instantiations run (passed as In below).
  Eigen::VectorXd q, v, a, tau;
  pinocchio::Data::Matrix6x jacobian;
};

namespace {

pinocchio::SE3 ToSE3(const Eigen::Isometry3d& pose) { return pinocchio::SE3(pose.linear(), pose.translation()); }

// The specialised joint types where the axis is a positive coordinate axis,
// the general ones otherwise (same dynamics, fewer operations).
pinocchio::JointIndex AddJoint(pinocchio::Model& model, pinocchio::JointIndex parent, const ChainJoint& joint,
                               const pinocchio::SE3& placement) {
  const Eigen::Vector3d& a = joint.axis;
  const bool x = a.isApprox(Eigen::Vector3d::UnitX(), 0.0);
  const bool y = a.isApprox(Eigen::Vector3d::UnitY(), 0.0);
  const bool z = a.isApprox(Eigen::Vector3d::UnitZ(), 0.0);
  const Eigen::VectorXd max_effort = Eigen::VectorXd::Constant(1, joint.effort_limit > 0 ? joint.effort_limit : 1e300);
  const Eigen::VectorXd max_velocity =
      Eigen::VectorXd::Constant(1, joint.velocity_limit > 0 ? joint.velocity_limit : 1e300);
  const Eigen::VectorXd lower = Eigen::VectorXd::Constant(1, joint.lower);
  const Eigen::VectorXd upper = Eigen::VectorXd::Constant(1, joint.upper);
  auto add = [&](const auto& joint_model) {
    return model.addJoint(parent, joint_model, placement, joint.name, max_effort, max_velocity, lower, upper);
  };
  if (joint.kind == JointKind::kRevolute) {
    if (x) return add(pinocchio::JointModelRX());
    if (y) return add(pinocchio::JointModelRY());
    if (z) return add(pinocchio::JointModelRZ());
    return add(pinocchio::JointModelRevoluteUnaligned(a));
  }
  if (x) return add(pinocchio::JointModelPX());
  if (y) return add(pinocchio::JointModelPY());
  if (z) return add(pinocchio::JointModelPZ());
  return add(pinocchio::JointModelPrismaticUnaligned(a));
}

// Pinocchio's library holds its algorithms compiled for Eigen::Ref
// arguments (PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION): passed as Refs, the
// calls below use that code instead of instantiating every algorithm for
// every joint type in this file.
using In = Eigen::Ref<const Eigen::VectorXd>;

void Load(ChainData::Impl& d, const JointVector& q) { d.q = q; }
void Load(ChainData::Impl& d, const JointVector& q, const JointVector& qd) {
  d.q = q;
  d.v = qd;
}

pinocchio::JointIndex JointId(const ChainModel& model, int link) {
  if (link < 0 || link >= model.num_joints()) {
    throw std::out_of_range("link " + std::to_string(link) + " of a " + std::to_string(model.num_joints()) +
                            "-joint chain");
  }
  return static_cast<pinocchio::JointIndex>(link + 1);  // 0 is the universe
}

}  // namespace

ChainModel::ChainModel(const SerialChain& chain) {
  ValidateSerialChain(chain);
  auto impl = std::make_shared<Impl>();
  impl->chain = chain;
  pinocchio::Model& m = impl->model;
  m.name = chain.name;
  pinocchio::JointIndex parent = 0;
  for (std::size_t i = 0; i < chain.joints.size(); ++i) {
    const ChainJoint& j = chain.joints[i];
    const Eigen::Isometry3d placement = i == 0 ? chain.base * j.origin : j.origin;
    const pinocchio::JointIndex id = AddJoint(m, parent, j, ToSE3(placement));
    for (const BodyPart& part : j.bodies) {
      m.appendBodyToJoint(id, pinocchio::Inertia(part.inertia.mass, part.inertia.com, part.inertia.inertia_com),
                          ToSE3(part.pose));
    }
    parent = id;
  }
  m.gravity.linear(chain.gravity);
  num_joints_ = chain.num_joints();
  impl_ = std::move(impl);
}

ChainModel::~ChainModel() = default;
ChainModel::ChainModel(const ChainModel&) = default;
ChainModel& ChainModel::operator=(const ChainModel&) = default;
const SerialChain& ChainModel::chain() const { return impl_->chain; }

ChainData::ChainData(const ChainModel& model) : impl_(std::make_unique<Impl>(model.impl().model)) {}
ChainData::~ChainData() = default;

JointMatrix MassMatrix(const ChainModel& model, ChainData& data, const JointVector& q) {
  ChainData::Impl& d = data.impl();
  Load(d, q);
  pinocchio::crba(model.impl().model, d.data, In(d.q));
  d.data.M.triangularView<Eigen::StrictlyLower>() = d.data.M.transpose().triangularView<Eigen::StrictlyLower>();
  return d.data.M;
}

JointMatrix CoriolisMatrix(const ChainModel& model, ChainData& data, const JointVector& q, const JointVector& qd) {
  ChainData::Impl& d = data.impl();
  Load(d, q, qd);
  return pinocchio::computeCoriolisMatrix(model.impl().model, d.data, In(d.q), In(d.v));
}

JointVector CoriolisTimesVelocity(const ChainModel& model, ChainData& data, const JointVector& q,
                                  const JointVector& qd) {
  ChainData::Impl& d = data.impl();
  Load(d, q, qd);
  const pinocchio::Model& m = model.impl().model;
  d.tau = pinocchio::nonLinearEffects(m, d.data, In(d.q), In(d.v));  // C q̇ + g
  return d.tau - pinocchio::computeGeneralizedGravity(m, d.data, In(d.q));
}

JointVector CoriolisTransposeTimesVelocity(const ChainModel& model, ChainData& data, const JointVector& q,
                                           const JointVector& qd) {
  ChainData::Impl& d = data.impl();
  Load(d, q, qd);
  const Eigen::MatrixXd& c = pinocchio::computeCoriolisMatrix(model.impl().model, d.data, In(d.q), In(d.v));
  d.tau.noalias() = c.transpose() * d.v;
  return d.tau;
}

JointVector GravityTorque(const ChainModel& model, ChainData& data, const JointVector& q) {
  ChainData::Impl& d = data.impl();
  Load(d, q);
  return pinocchio::computeGeneralizedGravity(model.impl().model, d.data, In(d.q));
}

JointVector InverseDynamics(const ChainModel& model, ChainData& data, const JointVector& q, const JointVector& qd,
                            const JointVector& qdd) {
  ChainData::Impl& d = data.impl();
  Load(d, q, qd);
  d.a = qdd;
  return pinocchio::rnea(model.impl().model, d.data, In(d.q), In(d.v), In(d.a));
}

JointVector JointFrictionTorque(const SerialChain& chain, const JointVector& qd) {
  JointVector tau(chain.num_joints());
  const double vs = chain.coulomb_smoothing_velocity;
  for (int i = 0; i < chain.num_joints(); ++i) {
    const ChainJoint& j = chain.joints[static_cast<std::size_t>(i)];
    tau[i] = j.viscous_friction * qd[i] + j.coulomb_friction * std::tanh(qd[i] / vs);
  }
  return tau;
}

JointVector MotorFrictionTorque(const SerialChain& chain, const JointVector& thetad) {
  JointVector tau = JointVector::Zero(chain.num_joints());
  if (!chain.flexible) return tau;
  const double vs = chain.coulomb_smoothing_velocity;
  for (int i = 0; i < chain.num_joints(); ++i) {
    const JointFlexibility& f = chain.flexibility[static_cast<std::size_t>(i)];
    tau[i] = f.motor_viscous_friction * thetad[i] + f.motor_coulomb_friction * std::tanh(thetad[i] / vs);
  }
  return tau;
}

JointVector ForwardDynamics(const ChainModel& model, ChainData& data, const JointVector& q, const JointVector& qd,
                            const JointVector& tau, const JointVector& tau_ext) {
  ChainData::Impl& d = data.impl();
  Load(d, q, qd);
  d.tau = tau + tau_ext - JointFrictionTorque(model.chain(), qd);
  return pinocchio::aba(model.impl().model, d.data, In(d.q), In(d.v), In(d.tau));
}

void FlexibleForwardDynamics(const ChainModel& model, ChainData& data, const JointVector& q, const JointVector& qd,
                             const JointVector& theta, const JointVector& thetad, const JointVector& tau,
                             const JointVector& tau_ext, JointVector* qdd, JointVector* thetadd) {
  const SerialChain& chain = model.chain();
  if (!chain.flexible) throw std::invalid_argument("FlexibleForwardDynamics: chain '" + chain.name + "' is rigid");
  const int n = chain.num_joints();
  JointVector transmission(n);
  JointVector rotor_inertia(n);
  for (int i = 0; i < n; ++i) {
    const JointFlexibility& f = chain.flexibility[static_cast<std::size_t>(i)];
    transmission[i] = f.stiffness * (theta[i] - q[i]) + f.damping * (thetad[i] - qd[i]);
    rotor_inertia[i] = f.rotor_inertia;
  }
  *qdd = ForwardDynamics(model, data, q, qd, transmission, tau_ext);
  *thetadd = (tau - transmission - MotorFrictionTorque(chain, thetad)).cwiseQuotient(rotor_inertia);
}

Eigen::Isometry3d LinkPose(const ChainModel& model, ChainData& data, const JointVector& q, int link) {
  const pinocchio::JointIndex id = JointId(model, link);
  ChainData::Impl& d = data.impl();
  Load(d, q);
  pinocchio::forwardKinematics(model.impl().model, d.data, In(d.q));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = d.data.oMi[id].rotation();
  pose.translation() = d.data.oMi[id].translation();
  return pose;
}

Eigen::Vector3d PointPosition(const ChainModel& model, ChainData& data, const JointVector& q, int link,
                              const Eigen::Vector3d& point_in_link) {
  return LinkPose(model, data, q, link) * point_in_link;
}

SpatialPointJacobian PointJacobian(const ChainModel& model, ChainData& data, const JointVector& q, int link,
                                   const Eigen::Vector3d& point_in_link) {
  const pinocchio::JointIndex id = JointId(model, link);
  ChainData::Impl& d = data.impl();
  Load(d, q);
  pinocchio::computeJointJacobians(model.impl().model, d.data, In(d.q));
  d.jacobian.setZero();
  pinocchio::getJointJacobian(model.impl().model, d.data, id, pinocchio::LOCAL_WORLD_ALIGNED, d.jacobian);
  // v_point = v_origin + ω × (R p): J = J_v − [R p]× J_ω.
  const Eigen::Vector3d r = d.data.oMi[id].rotation() * point_in_link;
  SpatialPointJacobian j(3, model.num_joints());
  for (int c = 0; c < model.num_joints(); ++c) {
    const Eigen::Vector3d w = d.jacobian.block<3, 1>(3, c);
    j.col(c) = d.jacobian.block<3, 1>(0, c) + w.cross(r);
  }
  return j;
}

JointVector PointForceJointTorque(const ChainModel& model, ChainData& data, const JointVector& q, int link,
                                  const Eigen::Vector3d& point_in_link, const Eigen::Vector3d& force_world) {
  return PointJacobian(model, data, q, link, point_in_link).transpose() * force_world;
}

double KineticEnergy(const ChainModel& model, ChainData& data, const JointVector& q, const JointVector& qd) {
  ChainData::Impl& d = data.impl();
  Load(d, q, qd);
  return pinocchio::computeKineticEnergy(model.impl().model, d.data, In(d.q), In(d.v));
}

double PotentialEnergy(const ChainModel& model, ChainData& data, const JointVector& q) {
  ChainData::Impl& d = data.impl();
  Load(d, q);
  return pinocchio::computePotentialEnergy(model.impl().model, d.data, In(d.q));
}

Eigen::VectorXd InertialParameters(const ChainModel& model) {
  const pinocchio::Model& m = model.impl().model;
  Eigen::VectorXd pi(kInertialParametersPerLink * model.num_joints());
  for (int i = 0; i < model.num_joints(); ++i) {
    pi.segment<kInertialParametersPerLink>(kInertialParametersPerLink * i) =
        m.inertias[static_cast<std::size_t>(i + 1)].toDynamicParameters();
  }
  return pi;
}

Eigen::MatrixXd JointTorqueRegressor(const ChainModel& model, ChainData& data, const JointVector& q,
                                     const JointVector& qd, const JointVector& qdd) {
  ChainData::Impl& d = data.impl();
  Load(d, q, qd);
  d.a = qdd;
  return pinocchio::computeJointTorqueRegressor(model.impl().model, d.data, d.q, d.v, d.a);
}

ChainDynamics::ChainDynamics(const SerialChain& chain)
    : chain_(std::make_shared<const SerialChain>(chain)),
      model_(std::make_shared<const ChainModel>(chain)),
      data_(std::make_unique<ChainData>(*model_)) {}
ChainDynamics::ChainDynamics(const ArmModel& arm)
    : chain_(std::make_shared<const SerialChain>(ToSerialChain(arm))), planar_(std::make_shared<const ArmModel>(arm)) {}
ChainDynamics::ChainDynamics(const Arm& arm) : chain_(std::make_shared<const SerialChain>(arm.chain)) {
  // The arm's own chain (a planar arm's is ToSerialChain of its parameters already).
  if (arm.planar) {
    planar_ = std::make_shared<const ArmModel>(*arm.planar);
  } else {
    model_ = std::make_shared<const ChainModel>(arm.chain);
    data_ = std::make_unique<ChainData>(*model_);
  }
}
ChainDynamics::ChainDynamics(const ChainDynamics& other)
    : chain_(other.chain_),
      model_(other.model_),
      data_(other.model_ ? std::make_unique<ChainData>(*other.model_) : nullptr),
      planar_(other.planar_) {}
ChainDynamics& ChainDynamics::operator=(const ChainDynamics& other) {
  if (this != &other) {
    chain_ = other.chain_;
    model_ = other.model_;
    data_ = other.model_ ? std::make_unique<ChainData>(*other.model_) : nullptr;
    planar_ = other.planar_;
  }
  return *this;
}
ChainDynamics::~ChainDynamics() = default;

const ChainModel& ChainDynamics::model() const {
  if (!model_) throw std::logic_error("ChainDynamics::model: a planar arm's dynamics have no Pinocchio model");
  return *model_;
}

JointMatrix ChainDynamics::MassMatrix(const JointVector& q) {
  return planar_ ? cdi::model::MassMatrix(*planar_, q) : cdi::model::MassMatrix(*model_, *data_, q);
}

JointVector ChainDynamics::CoriolisTransposeTimesVelocity(const JointVector& q, const JointVector& qd) {
  return planar_ ? cdi::model::CoriolisTransposeTimesVelocity(*planar_, q, qd)
                 : cdi::model::CoriolisTransposeTimesVelocity(*model_, *data_, q, qd);
}

JointVector ChainDynamics::CoriolisTimesVelocity(const JointVector& q, const JointVector& qd) {
  return planar_ ? JointVector(cdi::model::CoriolisMatrix(*planar_, q, qd) * qd)
                 : cdi::model::CoriolisTimesVelocity(*model_, *data_, q, qd);
}

JointVector ChainDynamics::MotorFrictionTorque(const JointVector& thetad) const {
  return planar_ ? cdi::model::MotorFrictionTorque(*planar_, thetad) : cdi::model::MotorFrictionTorque(*chain_, thetad);
}

SpatialPointJacobian ChainDynamics::PointJacobian(const JointVector& q, int link,
                                                  const Eigen::Vector3d& point_in_link) {
  if (!planar_) return cdi::model::PointJacobian(*model_, *data_, q, link, point_in_link);
  SpatialPointJacobian j = SpatialPointJacobian::Zero(3, num_joints());
  j.topRows<2>() = cdi::model::PointJacobian(*planar_, q, link, point_in_link.head<2>());
  return j;
}

Eigen::Vector3d ChainDynamics::PointPosition(const JointVector& q, int link, const Eigen::Vector3d& point_in_link) {
  if (!planar_) return cdi::model::PointPosition(*model_, *data_, q, link, point_in_link);
  const Eigen::Vector2d p = cdi::model::PointPosition(*planar_, q, link, point_in_link.head<2>());
  return {p.x(), p.y(), 0.0};
}

JointVector ChainDynamics::GravityTorque(const JointVector& q) {
  return planar_ ? cdi::model::GravityTorque(*planar_, q) : cdi::model::GravityTorque(*model_, *data_, q);
}

JointVector ChainDynamics::JointFrictionTorque(const JointVector& qd) const {
  return planar_ ? cdi::model::JointFrictionTorque(*planar_, qd) : cdi::model::JointFrictionTorque(*chain_, qd);
}

JointVector ChainDynamics::TransmissionTorque(const JointVector& q, const JointVector& qd, const JointVector& theta,
                                              const JointVector& thetad) const {
  if (planar_) return cdi::model::TransmissionTorque(*planar_, q, qd, theta, thetad);
  const SerialChain& c = *chain_;
  JointVector tau = JointVector::Zero(c.num_joints());
  if (!c.flexible) return tau;
  for (int i = 0; i < c.num_joints(); ++i) {
    const JointFlexibility& f = c.flexibility[static_cast<std::size_t>(i)];
    tau[i] = f.stiffness * (theta[i] - q[i]) + f.damping * (thetad[i] - qd[i]);
  }
  return tau;
}

}  // namespace cdi::model
