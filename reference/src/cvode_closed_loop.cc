#include "cdi/reference/cvode_closed_loop.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "cdi/model/chain_dynamics.h"
#include "sundials_support.h"

namespace cdi::reference {

using model::Arm;
using model::ChainData;
using model::ChainModel;
using model::JointFlexibility;
using model::JointVector;
using model::MeasuredState;
using model::SerialChain;
using observer::ObserverConfig;
using observer::ObserverGains;
using observer::ObserverKind;
using plant::ForceProfile;
using plant::ForceSpec;
using reaction::TrackingController;
namespace {

using namespace internal;  // the SUNDIALS owners

// A chain's Pinocchio model with its own workspace (one per model the
// right-hand side evaluates: the plant's and each observer's).
struct Dynamics {
  explicit Dynamics(const SerialChain& c) : chain(c), model(chain), data(model) {}
  SerialChain chain;
  ChainModel model;
  mutable ChainData data;
};

// K(θ − q) + D(θ̇ − q̇) [N·m]: what the springs put on the links.
JointVector Transmission(const SerialChain& c, const MeasuredState& x) {
  JointVector tau(x.q.size());
  for (Eigen::Index i = 0; i < x.q.size(); ++i) {
    const JointFlexibility& f = c.flexibility[static_cast<std::size_t>(i)];
    tau[i] = f.stiffness * (x.theta[i] - x.q[i]) + f.damping * (x.thetad[i] - x.qd[i]);
  }
  return tau;
}

// ---- The closed-loop ODE ---------------------------------------------------

// State layout: [q | q̇ | (θ | θ̇) | per observer: p̂ (| z)].
class ClosedLoopOde {
 public:
  explicit ClosedLoopOde(const ReferenceSetup& s)
      : s_(s),
        controller_(s.arm, s.scenario.trajectory, s.tracking),
        plant_(s.arm.chain),
        n_(s.arm.num_joints()),
        flexible_(s.arm.flexible()) {
    size_ = (flexible_ ? 4 : 2) * n_;
    observers_.reserve(s_.observers.size());
    for (const ObserverConfig& o : s_.observers) {
      if (o.gains.kind != ObserverKind::kFirstOrder && o.gains.kind != ObserverKind::kSecondOrder) {
        throw std::invalid_argument("RunReference: observer '" + o.name +
                                    "' is not a first- or second-order momentum observer (the reference integrates "
                                    "only those)");
      }
      observers_.push_back(std::make_unique<Dynamics>(o.Model(s_.arm).chain));
      offsets_.push_back(size_);
      size_ += (o.gains.kind == ObserverKind::kSecondOrder ? 2 : 1) * n_;
    }
  }

  int size() const { return size_; }

  void Unpack(const double* y, MeasuredState* x) const {
    x->q = Eigen::Map<const Eigen::VectorXd>(y, n_);
    x->qd = Eigen::Map<const Eigen::VectorXd>(y + n_, n_);
    if (flexible_) {
      x->theta = Eigen::Map<const Eigen::VectorXd>(y + 2 * n_, n_);
      x->thetad = Eigen::Map<const Eigen::VectorXd>(y + 3 * n_, n_);
    } else {
      x->theta = x->q;
      x->thetad = x->qd;
    }
  }

  /// τ_e = Σ Jᵀ F at time t for the state's q.
  JointVector ExternalTorque(double t, const JointVector& q) const {
    JointVector tau = JointVector::Zero(n_);
    for (const ForceSpec& f : s_.scenario.forces) {
      const double a = f.Magnitude(t);
      if (a == 0.0) continue;
      Eigen::Vector3d force = a * f.vector;
      if (f.body_fixed_direction) force = model::LinkPose(plant_.model, plant_.data, q, f.link).linear() * force;
      tau += model::PointForceJointTorque(plant_.model, plant_.data, q, f.link, f.point, force);
    }
    return tau;
  }

  JointVector ControllerTorque(double t, const double* y) const {
    MeasuredState x;
    x.time = t;
    Unpack(y, &x);
    return controller_.Compute(x);
  }

  /// Residual of observer i from the state vector.
  JointVector Residual(std::size_t i, const double* y) const {
    MeasuredState x;
    Unpack(y, &x);
    const ObserverGains& g = s_.observers[i].gains;
    const int off = offsets_[i];
    const Dynamics& m = *observers_[i];
    const JointVector p = model::MassMatrix(m.model, m.data, x.q) * x.qd;
    const JointVector e = p - JointVector(Eigen::Map<const Eigen::VectorXd>(y + off, n_));
    JointVector r = g.k1.cwiseProduct(e);
    if (g.kind == ObserverKind::kSecondOrder) r += Eigen::Map<const Eigen::VectorXd>(y + off + n_, n_);
    return r;
  }

  void Rhs(double t, const double* y, double* ydot) const {
    MeasuredState x;
    Unpack(y, &x);
    const JointVector tau = hold_ ? held_tau_ : ControllerTorque(t, y);
    const JointVector tau_ext = ExternalTorque(t, x.q);
    JointVector qdd, thetadd;
    if (flexible_) {
      model::FlexibleForwardDynamics(plant_.model, plant_.data, x.q, x.qd, x.theta, x.thetad, tau, tau_ext, &qdd,
                                     &thetadd);
    } else {
      qdd = model::ForwardDynamics(plant_.model, plant_.data, x.q, x.qd, tau, tau_ext);
    }
    Eigen::Map<Eigen::VectorXd>(ydot, n_) = x.qd;
    Eigen::Map<Eigen::VectorXd>(ydot + n_, n_) = qdd;
    if (flexible_) {
      Eigen::Map<Eigen::VectorXd>(ydot + 2 * n_, n_) = x.thetad;
      Eigen::Map<Eigen::VectorXd>(ydot + 3 * n_, n_) = thetadd;
    }
    for (std::size_t i = 0; i < s_.observers.size(); ++i) {
      const ObserverConfig& o = s_.observers[i];
      const Dynamics& m = *observers_[i];
      JointVector beta = model::CoriolisTransposeTimesVelocity(m.model, m.data, x.q, x.qd) -
                         model::GravityTorque(m.model, m.data, x.q);
      if (o.friction_compensation) beta -= model::JointFrictionTorque(m.chain, x.qd);
      beta += m.chain.flexible ? Transmission(m.chain, x) : tau;
      const JointVector r = Residual(i, y);
      const int off = offsets_[i];
      Eigen::Map<Eigen::VectorXd>(ydot + off, n_) = beta + r;
      if (o.gains.kind == ObserverKind::kSecondOrder) {
        const JointVector p = model::MassMatrix(m.model, m.data, x.q) * x.qd;
        const JointVector e = p - JointVector(Eigen::Map<const Eigen::VectorXd>(y + off, n_));
        Eigen::Map<Eigen::VectorXd>(ydot + off + n_, n_) = o.gains.k2.cwiseProduct(e) - o.gains.k3.cwiseProduct(r);
      }
    }
    ++rhs_evaluations_;
  }

  /// Initial state: on the trajectory, flexible motors at the spring
  /// deflection of the rigid inverse dynamics at q̈ = 0 (as SimbodyChainPlant::
  /// ResetOnTrajectory), observers at p̂ = p, z = 0.
  void Initial(double* y) const {
    JointVector q, qd, qdd;
    s_.scenario.trajectory.Evaluate(0.0, &q, &qd, &qdd);
    Eigen::Map<Eigen::VectorXd>(y, n_) = q;
    Eigen::Map<Eigen::VectorXd>(y + n_, n_) = qd;
    if (flexible_) {
      JointVector theta = q;
      const JointVector spring = model::CoriolisTimesVelocity(plant_.model, plant_.data, q, qd) +
                                 model::GravityTorque(plant_.model, plant_.data, q) +
                                 model::JointFrictionTorque(plant_.chain, qd);
      for (int i = 0; i < n_; ++i) theta[i] += spring[i] / s_.arm.flexibility(i).stiffness;
      Eigen::Map<Eigen::VectorXd>(y + 2 * n_, n_) = theta;
      Eigen::Map<Eigen::VectorXd>(y + 3 * n_, n_) = qd;
    }
    for (std::size_t i = 0; i < s_.observers.size(); ++i) {
      const int off = offsets_[i];
      const Dynamics& m = *observers_[i];
      Eigen::Map<Eigen::VectorXd>(y + off, n_) = model::MassMatrix(m.model, m.data, q) * qd;
      if (s_.observers[i].gains.kind == ObserverKind::kSecondOrder) {
        Eigen::Map<Eigen::VectorXd>(y + off + n_, n_).setZero();
      }
    }
  }

  void Hold(const JointVector& tau) {
    hold_ = true;
    held_tau_ = tau;
  }
  long rhs_evaluations() const { return rhs_evaluations_; }

 private:
  const ReferenceSetup& s_;
  TrackingController controller_;
  Dynamics plant_;
  int n_;
  bool flexible_;
  int size_ = 0;
  std::vector<std::unique_ptr<Dynamics>> observers_;  // each keeps its address (its workspace points at its model)
  std::vector<int> offsets_;
  bool hold_ = false;
  JointVector held_tau_;
  mutable long rhs_evaluations_ = 0;
};

}  // namespace

ReferenceResult RunReference(const ReferenceSetup& setup) {
  CheckSundialsIsTheOneLinked();
  ClosedLoopOde ode(setup);
  DenseBdf solver(ode, setup.rtol, setup.atol);
  Vector& y = solver.y;
  Cvode& cv = solver.cv;

  const int n = setup.arm.num_joints();
  const double dt = setup.control_period;
  const double duration = setup.duration.value_or(0.0) > 0 ? *setup.duration : setup.scenario.duration;
  const long steps = static_cast<long>(duration / dt + 0.5);
  std::vector<double> breaks;
  for (const ForceSpec& f : setup.scenario.forces) {
    breaks.push_back(f.onset);
    if (f.profile == ForceProfile::kRamp) breaks.push_back(f.onset + f.rise_time);
    if (f.profile == ForceProfile::kPulse || f.profile == ForceProfile::kHalfSine)
      breaks.push_back(f.onset + f.duration);
  }
  std::sort(breaks.begin(), breaks.end());

  ReferenceResult result;
  JointVector applied = JointVector::Zero(n);
  double t = 0.0;
  // Integrates to `target`, stopping exactly at it (and re-initialising
  // there so that the next interval starts clean).
  auto advance = [&](double target) {
    if (target <= t) return;
    Check(CVodeSetStopTime(cv.mem, target), "CVodeSetStopTime");
    double reached = t;
    while (reached < target) {
      const int flag = CVode(cv.mem, target, y.v, &reached, CV_NORMAL);
      Check(flag, "CVode");
    }
    t = target;
    Check(CVodeReInit(cv.mem, t, y.v), "CVodeReInit");
  };
  for (long k = 0; k <= steps; ++k) {
    const double tk = static_cast<double>(k) * dt;
    ReferenceSample s;
    s.t = tk;
    MeasuredState x;
    ode.Unpack(y.data(), &x);
    s.q = x.q;
    s.qd = x.qd;
    s.theta = x.theta;
    s.thetad = x.thetad;
    s.tau = applied;
    s.tau_ext = ode.ExternalTorque(tk, x.q);
    for (std::size_t i = 0; i < setup.observers.size(); ++i) s.r.push_back(ode.Residual(i, y.data()));
    result.samples.push_back(std::move(s));
    if (k == steps) break;
    const double tk1 = static_cast<double>(k + 1) * dt;
    if (setup.hold_torque) {
      applied = ode.ControllerTorque(tk, y.data());
      ode.Hold(applied);
    }
    for (double b : breaks) {
      if (b > tk + 1e-9 && b < tk1 - 1e-9) advance(b);
    }
    if (setup.hold_torque) {
      advance(tk1);
    } else {
      // Continuous controller: only breakpoints need a restart.
      Check(CVodeSetStopTime(cv.mem, tk1), "CVodeSetStopTime");
      double reached = t;
      while (reached < tk1) Check(CVode(cv.mem, tk1, y.v, &reached, CV_NORMAL), "CVode");
      t = tk1;
      const bool at_break =
          std::any_of(breaks.begin(), breaks.end(), [&](double b) { return std::abs(b - tk1) < 1e-9; });
      if (at_break) Check(CVodeReInit(cv.mem, t, y.v), "CVodeReInit");
      applied = ode.ControllerTorque(tk1, y.data());
    }
  }
  long nst = 0;
  Check(CVodeGetNumSteps(cv.mem, &nst), "CVodeGetNumSteps");
  result.cvode_steps = nst;
  result.rhs_evaluations = ode.rhs_evaluations();
  return result;
}

}  // namespace cdi::reference
