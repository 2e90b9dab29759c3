/// embed_observer — cdi's momentum observer inside someone else's 1 kHz loop.
///
/// The "robot" here is the user's own: a two-link arm integrated with RK4 at
/// 10 kHz from cdi::model's rigid-body dynamics (no Simbody, no LCM), a PD +
/// gravity controller, and at t = 1 s a push of 1 N·m on joint 1 (a force on
/// link 1). Every 1 ms the loop hands the sampled state to a
/// cdi::observer::Monitor: a momentum observer (second order, eq. 12), a
/// constant band (eq. 15, r0 = 0, K4 = 0, K5 = 0.05 N·m) and the collision
/// logic; it reports the latch, the isolated link (eqs. 13–14), the force
/// estimate and r against τ_e.
/// Nothing in the loop allocates. Exit code 0 only if the collision latched
/// within 5 ms, on link 1, with no latch before the push, and r settled to
/// τ_e within 1e-3 N·m (the observer and the plant share the model exactly).
#include <cdi/model/arm_dynamics.h>
#include <cdi/observer/monitor.h>

#include <cmath>
#include <cstdio>

int main() {
  using cdi::model::JointVector;
  cdi::model::ArmModel arm;
  arm.name = "users_arm";
  for (double length : {0.5, 0.4}) {
    cdi::model::LinkParameters l;
    l.length = length;
    l.mass = length == 0.5 ? 2.0 : 1.2;
    l.com = {length / 2, 0.0};
    l.inertia_com = l.mass * length * length / 12.0;
    l.viscous_friction = 0.05;
    arm.links.push_back(l);
  }

  cdi::observer::ObserverConfig observer;  // the model: the arm as described (no mass or friction scale)
  observer.name = "second_order";
  observer.gains.kind = cdi::observer::ObserverKind::kSecondOrder;
  observer.gains.k1 = JointVector::Constant(2, 1000.0);
  observer.gains.k2 = JointVector::Constant(2, 250000.0);
  observer.gains.k3 = JointVector::Constant(2, 100.0);
  const double dt = 1e-3;
  cdi::observer::Threshold band;
  band.r0 = JointVector::Zero(2);
  band.k4 = JointVector::Zero(2);
  band.k5 = JointVector::Constant(2, 0.05);
  band.active_after = 0.2;  // [s] the observer's start-up
  cdi::observer::Monitor monitor(observer, band, arm, dt);

  JointVector q = JointVector::Zero(2), qd = JointVector::Zero(2);
  const JointVector q_goal = (JointVector(2) << 0.6, -0.4).finished();
  cdi::model::MeasuredState x;
  x.q = q;
  x.qd = qd;
  x.theta = q;
  x.thetad = qd;
  x.tau_motor = JointVector::Zero(2);
  x.tau_elastic = x.tau_motor;
  JointVector tau_ext = JointVector::Zero(2);
  bool early_latch = false;
  for (long k = 0; k <= 2000; ++k) {  // 2 s at 1 kHz
    const double t = k * dt;
    x.step = k;
    x.time = t;
    x.q = q;
    x.qd = qd;
    x.theta = q;
    x.thetad = qd;
    const bool latched = k == 0 ? monitor.Restart(x, 0.0) : monitor.Update(x);
    if (latched && t < 1.0) early_latch = true;
    // The user's controller: PD + gravity, held for the next millisecond.
    const JointVector tau = 60.0 * (q_goal - q) - 8.0 * qd + cdi::model::GravityTorque(arm, q);
    x.tau_motor = tau;
    x.tau_elastic = tau;
    tau_ext = JointVector::Zero(2);
    if (t >= 1.0 - 1e-12) tau_ext[0] = 1.0;  // the push, from t = 1 s on
    for (int i = 0; i < 10; ++i) {           // RK4 at 10 kHz
      const double h = dt / 10;
      auto f = [&](const JointVector& qq, const JointVector& vv) {
        return cdi::model::ForwardDynamics(arm, qq, vv, tau, tau_ext);
      };
      const JointVector a1 = f(q, qd);
      const JointVector a2 = f(q + h / 2 * qd, qd + h / 2 * a1);
      const JointVector a3 = f(q + h / 2 * (qd + h / 2 * a1), qd + h / 2 * a2);
      const JointVector a4 = f(q + h * (qd + h / 2 * a2), qd + h * a3);
      q += h * (qd + h / 6 * (a1 + a2 + a3));
      qd += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    }
  }
  const cdi::observer::Detection& d = monitor.detection();
  const JointVector& r = monitor.residual();
  const double delay = d.collision_time ? *d.collision_time - 1.0 : -1.0;
  const double error = (r - tau_ext).cwiseAbs().maxCoeff();
  std::printf(
      "embed_observer: collision %s at t = %.3f s (delay %.1f ms), link %d, force estimate (%.2f, %.2f) N; "
      "r = (%.4f, %.4f) N·m, tau_e = (%.1f, %.1f) N·m, |r - tau_e| = %.1e\n",
      d.collision ? "latched" : "NOT latched", d.collision_time.value_or(-1.0), delay * 1e3,
      d.collision_link.value_or(-1) + 1, d.force_estimate.x(), d.force_estimate.y(), r[0], r[1], tau_ext[0], tau_ext[1],
      error);
  const bool ok = d.collision && !early_latch && delay >= 0.0 && delay <= 5e-3 && d.collision_link == 0 && error < 1e-3;
  std::printf("embed_observer: %s\n", ok ? "OK" : "FAILED");
  return ok ? 0 : 1;
}
