#include "cdi/reference/chain_reference.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "cdi/model/chain_dynamics.h"
#include "sundials_support.h"

namespace cdi::reference {

using model::ChainData;
using model::ChainModel;
using model::CoriolisTimesVelocity;
using model::CoriolisTransposeTimesVelocity;
using model::FlexibleForwardDynamics;
using model::ForwardDynamics;
using model::GravityTorque;
using model::InverseDynamics;
using model::JointFlexibility;
using model::JointFrictionTorque;
using model::JointVector;
using model::LinkPose;
using model::MassMatrix;
using model::PointForceJointTorque;
using model::SerialChain;
using plant::ChainForce;
using plant::ForceProfile;
namespace {

using namespace internal;  // NOLINT: the SUNDIALS owners

// State layout: [q | q̇ | (θ | θ̇) | p̂ | z].
class ChainLoopOde {
 public:
  explicit ChainLoopOde(const ChainReferenceSetup& s)
      : s_(s), model_(s.chain), data_(model_), n_(s.chain.num_joints()) {
    const auto check = [&](const JointVector& v, const char* name) {
      if (v.size() != n_) {
        throw std::invalid_argument(std::string("RunChainReference: '") + name + "' has " + std::to_string(v.size()) +
                                    " entries; expected " + std::to_string(n_));
      }
    };
    check(s.k1, "k1");
    check(s.k2, "k2");
    check(s.k3, "k3");
    if (s.chain.flexible) {
      check(s.motor_kp, "motor_kp");
      check(s.motor_kd, "motor_kd");
    } else {
      check(s.kp, "kp");
      check(s.kd, "kd");
    }
    check(s.trajectory.q0, "trajectory.q0");
    links_ = s.chain.flexible ? 4 : 2;
    size_ = (links_ + 2) * n_;
  }

  int size() const { return size_; }
  const ChainModel& model() const { return model_; }

  JointVector Seg(const double* y, int block) const { return Eigen::Map<const Eigen::VectorXd>(y + block * n_, n_); }

  JointVector ExternalTorque(double t, const JointVector& q) {
    JointVector tau = JointVector::Zero(n_);
    for (const ChainForce& f : s_.forces) {
      const double a = f.Magnitude(t);
      if (a == 0.0) continue;
      Eigen::Vector3d force = a * f.vector;
      if (f.body_fixed_direction) force = LinkPose(model_, data_, q, f.link).linear() * force;
      tau += PointForceJointTorque(model_, data_, q, f.link, f.point, force);
    }
    return tau;
  }

  JointVector Controller(double t, const double* y) {
    JointVector qd_ref, q_ref, qdd_ref;
    s_.trajectory.Evaluate(t, &q_ref, &qd_ref, &qdd_ref);
    const JointVector q = Seg(y, 0), qd = Seg(y, 1);
    const SerialChain& c = s_.chain;
    if (!c.flexible) {
      const JointVector a = qdd_ref + s_.kp.cwiseProduct(q_ref - q) + s_.kd.cwiseProduct(qd_ref - qd);
      return InverseDynamics(model_, data_, q, qd, a) + JointFrictionTorque(c, qd);
    }
    const JointVector theta = Seg(y, 2), thetad = Seg(y, 3);
    const JointVector g = GravityTorque(model_, data_, q_ref);
    JointVector tau(n_);
    for (int i = 0; i < n_; ++i) {
      const double theta_ref = q_ref[i] + g[i] / c.flexibility[static_cast<std::size_t>(i)].stiffness;
      tau[i] = g[i] + s_.motor_kp[i] * (theta_ref - theta[i]) + s_.motor_kd[i] * (qd_ref[i] - thetad[i]);
    }
    return tau;
  }

  // The observer's known force β without its residual (see the header).
  JointVector Beta(const double* y, const JointVector& tau) {
    const JointVector q = Seg(y, 0), qd = Seg(y, 1);
    const SerialChain& c = s_.chain;
    JointVector beta = CoriolisTransposeTimesVelocity(model_, data_, q, qd) - GravityTorque(model_, data_, q) -
                       JointFrictionTorque(c, qd);
    if (!c.flexible) return beta + tau;
    const JointVector theta = Seg(y, 2), thetad = Seg(y, 3);
    for (int i = 0; i < n_; ++i) {
      const JointFlexibility& f = c.flexibility[static_cast<std::size_t>(i)];
      beta[i] += f.stiffness * (theta[i] - q[i]) + f.damping * (thetad[i] - qd[i]);
    }
    return beta;
  }

  JointVector Residual(const double* y) {
    const JointVector q = Seg(y, 0), qd = Seg(y, 1);
    const JointVector p = MassMatrix(model_, data_, q) * qd;
    return s_.k1.cwiseProduct(p - Seg(y, links_)) + Seg(y, links_ + 1);
  }

  void Rhs(double t, const double* y, double* ydot) {
    const JointVector q = Seg(y, 0), qd = Seg(y, 1);
    const JointVector tau = Controller(t, y);
    const JointVector tau_e = ExternalTorque(t, q);
    auto out = [&](int block, const JointVector& v) { Eigen::Map<Eigen::VectorXd>(ydot + block * n_, n_) = v; };
    out(0, qd);
    if (s_.chain.flexible) {
      JointVector qdd, thdd;
      FlexibleForwardDynamics(model_, data_, q, qd, Seg(y, 2), Seg(y, 3), tau, tau_e, &qdd, &thdd);
      out(1, qdd);
      out(2, Seg(y, 3));
      out(3, thdd);
    } else {
      out(1, ForwardDynamics(model_, data_, q, qd, tau, tau_e));
    }
    const JointVector p = MassMatrix(model_, data_, q) * qd;
    const JointVector e = p - Seg(y, links_);
    const JointVector z = Seg(y, links_ + 1);
    const JointVector r = s_.k1.cwiseProduct(e) + z;
    out(links_, Beta(y, tau) + r);
    out(links_ + 1, s_.k2.cwiseProduct(e) - s_.k3.cwiseProduct(r));
  }

  void Initial(double* y) {
    JointVector q, qd, qdd;
    s_.trajectory.Evaluate(0.0, &q, &qd, &qdd);
    Eigen::Map<Eigen::VectorXd>(y, size_).setZero();
    Eigen::Map<Eigen::VectorXd>(y, n_) = q;
    Eigen::Map<Eigen::VectorXd>(y + n_, n_) = qd;
    if (s_.chain.flexible) {
      const JointVector spring = CoriolisTimesVelocity(model_, data_, q, qd) + GravityTorque(model_, data_, q) +
                                 JointFrictionTorque(s_.chain, qd);
      JointVector theta = q;
      for (int i = 0; i < n_; ++i) {
        theta[i] += spring[i] / s_.chain.flexibility[static_cast<std::size_t>(i)].stiffness;
      }
      Eigen::Map<Eigen::VectorXd>(y + 2 * n_, n_) = theta;
      Eigen::Map<Eigen::VectorXd>(y + 3 * n_, n_) = qd;
    }
    // p̂(0) = p(0), z(0) = 0: r(0) = 0.
    Eigen::Map<Eigen::VectorXd>(y + links_ * n_, n_) = MassMatrix(model_, data_, q) * qd;
  }

 private:
  const ChainReferenceSetup& s_;
  ChainModel model_;
  ChainData data_;
  int n_ = 0;
  int links_ = 2;
  int size_ = 0;
};

}  // namespace

ChainReferenceResult RunChainReference(const ChainReferenceSetup& setup) {
  CheckSundialsIsTheOneLinked();
  ChainLoopOde ode(setup);
  DenseBdf solver(ode, setup.rtol, setup.atol);
  Vector& y = solver.y;
  Cvode& cv = solver.cv;

  std::vector<double> breaks;
  for (const ChainForce& f : setup.forces) {
    breaks.push_back(f.onset);
    if (f.profile == ForceProfile::kRamp) breaks.push_back(f.onset + f.rise_time);
    if (f.profile == ForceProfile::kPulse || f.profile == ForceProfile::kHalfSine) {
      breaks.push_back(f.onset + f.duration);
    }
  }
  std::sort(breaks.begin(), breaks.end());
  const long steps = static_cast<long>(setup.duration / setup.sample_period + 0.5);
  ChainReferenceResult result;
  double t = 0.0;
  auto advance = [&](double target, bool reinit) {
    Check(CVodeSetStopTime(cv.mem, target), "CVodeSetStopTime");
    double reached = t;
    while (reached < target) Check(CVode(cv.mem, target, y.v, &reached, CV_NORMAL), "CVode");
    t = target;
    if (reinit) Check(CVodeReInit(cv.mem, t, y.v), "CVodeReInit");
  };
  for (long k = 0; k <= steps; ++k) {
    const double tk = static_cast<double>(k) * setup.sample_period;
    ChainReferenceSample s;
    s.t = tk;
    s.q = ode.Seg(y.data(), 0);
    s.qd = ode.Seg(y.data(), 1);
    s.theta = setup.chain.flexible ? ode.Seg(y.data(), 2) : s.q;
    s.thetad = setup.chain.flexible ? ode.Seg(y.data(), 3) : s.qd;
    s.tau_ext = ode.ExternalTorque(tk, s.q);
    s.r = ode.Residual(y.data());
    result.samples.push_back(std::move(s));
    if (k == steps) break;
    const double tk1 = static_cast<double>(k + 1) * setup.sample_period;
    for (double b : breaks) {
      if (b > tk + 1e-9 && b < tk1 - 1e-9) advance(b, true);
    }
    const bool at_break = std::any_of(breaks.begin(), breaks.end(), [&](double b) { return std::abs(b - tk1) < 1e-9; });
    advance(tk1, at_break);
  }
  long nst = 0;
  Check(CVodeGetNumSteps(cv.mem, &nst), "CVodeGetNumSteps");
  result.cvode_steps = nst;
  return result;
}

}  // namespace cdi::reference
