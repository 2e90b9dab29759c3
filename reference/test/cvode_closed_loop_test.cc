// The CVODE reference: continuous observers against τ_e and against the
// analytic transfer functions, the Simbody plant against the reference, and
// the discrete observers against the continuous ones.
#include "cdi/reference/cvode_closed_loop.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "cdi/observer/momentum_observer.h"
#include "cdi/sim/reference_comparison.h"
#include "test_arms.h"

namespace cdi::reference {

using model::ArmModel;
using model::JointVector;
using model::Trajectory;
using observer::ContinuousStepResponse;
using observer::LoadObserverConfig;
using observer::ObserverConfig;
using observer::ObserverGains;
using plant::LoadScenario;
using plant::PlantIntegrator;
using plant::PlantIntegratorName;
using plant::PlantOptions;
using reaction::LoadTrackingGains;
using sim::ClosedLoopSetup;
using sim::CompareDiscreteObservers;
using sim::DiscretizationCheck;
using sim::MaxAngleDifference;
using sim::RunClosedLoop;
namespace {

using test::SourcePath;

struct ArmCase {
  const char* name;
  ArmModel (*load)();
};
const ArmCase kArms[] = {{"rigid", test::RigidArm}, {"flexible", test::FlexibleArm}};

ReferenceSetup PaperReference(const ArmModel& arm, const char* scenario, bool exact_observers) {
  ReferenceSetup s;
  s.arm = arm;
  s.scenario = LoadScenario(SourcePath(scenario), arm);
  s.tracking = LoadTrackingGains(SourcePath("config/controllers/tracking.yaml"), arm);
  for (const char* o : {"first_order", "second_order"}) {
    ObserverConfig c = LoadObserverConfig(SourcePath(std::string("config/observers/") + o + ".yaml"), 2);
    if (exact_observers) c.model_mass_scale = 1.0;
    s.observers.push_back(c);
  }
  return s;
}

TEST(CvodeReference, ContinuousObserversConvergeToTauExt) {
  // Case A, continuous controller, exact observer models: after 4 s of the
  // force the first order's transient is e^{−5·4} ≈ 2e-9 of τ_e, the second
  // order's far less; CVODE at rtol 1e-10 leaves the rest. Bound: 1e-8 relative.
  for (const ArmCase& a : kArms) {
    ReferenceSetup s = PaperReference(a.load(), "config/scenarios/paper_case_a.yaml", true);
    s.hold_torque = false;
    const ReferenceResult res = RunReference(s);
    const ReferenceSample& last = res.samples.back();
    ASSERT_NEAR(last.t, 10.0, 1e-12);
    const double scale = last.tau_ext.cwiseAbs().maxCoeff();
    ASSERT_NEAR(scale, 1.0, 1e-12);
    for (std::size_t o = 0; o < 2; ++o) {
      const double rel = (last.r[o] - last.tau_ext).cwiseAbs().maxCoeff() / scale;
      std::printf("%s %s: |r - tau_e|/|tau_e| = %.2e (CVODE steps %ld)\n", a.name, s.observers[o].name.c_str(), rel,
                  res.cvode_steps);
      EXPECT_LT(rel, 1e-8) << a.name << " " << s.observers[o].name;
    }
  }
}

TEST(CvodeReference, ContinuousResidualFollowsAnalyticStepResponses) {
  // The arm holds still; at t = 1 s a 2 N force perpendicular to link 1 at
  // its end gives an exact step τ_e,1 = 1 N·m (independent of q), τ_e,2 = 0.
  for (const ArmCase& a : kArms) {
    ReferenceSetup s = PaperReference(a.load(), "config/scenarios/paper_case_a.yaml", true);
    s.hold_torque = false;
    s.scenario.trajectory.kind = Trajectory::Kind::kHold;
    s.scenario.trajectory.q0 = JointVector::Constant(2, -0.4);
    s.scenario.forces[0].onset = 1.0;
    s.duration = 2.0;
    const ReferenceResult res = RunReference(s);
    double worst[2] = {0, 0};
    for (const ReferenceSample& x : res.samples) {
      for (std::size_t o = 0; o < 2; ++o) {
        const ObserverGains& g = s.observers[o].gains;
        const double expected = x.t > 1.0 ? ContinuousStepResponse(g.k1[0], g.k2[0], g.k3[0], x.t - 1.0) : 0.0;
        worst[o] = std::max(worst[o], std::abs(x.r[o][0] - expected));
        worst[o] = std::max(worst[o], std::abs(x.r[o][1]));
      }
    }
    for (std::size_t o = 0; o < 2; ++o) {
      std::printf("%s %s: max |r - step response| = %.2e N·m\n", a.name, s.observers[o].name.c_str(), worst[o]);
      EXPECT_LT(worst[o], 1e-8);
    }
  }
}

TEST(CvodeReference, SimbodyPlantMatchesReferenceWithHeldTorque) {
  // Same arm, controller and force, torque held over each 1 ms period in
  // both; only the integrators differ. The claims of simbody_chain.h
  // (PlantOptions): the default and rk3 at 1e-6 within 1e-6 rad; rk2 at
  // 1e-4, the ≥ 50× setting, within 1e-5 rad (second order: measured 3.3e-6
  // rigid, 2.6e-6 flexible; 3× margin).
  struct Claim {
    PlantIntegrator integrator;
    double accuracy;
    double bound;
  };
  const Claim claims[] = {{PlantIntegrator::kRungeKuttaMerson, PlantOptions{}.accuracy, 1e-6},
                          {PlantIntegrator::kRungeKutta3, 1e-6, 1e-6},
                          {PlantIntegrator::kRungeKutta2, 1e-4, 1e-5}};
  for (const ArmCase& a : kArms) {
    ReferenceSetup r = PaperReference(a.load(), "config/scenarios/paper_case_a.yaml", false);
    r.observers.clear();
    const ReferenceResult reference = RunReference(r);
    for (const Claim& c : claims) {
      ClosedLoopSetup p;
      p.arm = r.arm;
      p.scenario = r.scenario;
      p.tracking = r.tracking;
      p.plant.integrator = c.integrator;
      p.plant.accuracy = c.accuracy;
      const double worst = MaxAngleDifference(RunClosedLoop(p), reference);
      std::printf("%s %s %.0e: max |q_simbody - q_cvode| over 10 s = %.2e rad\n", a.name,
                  PlantIntegratorName(c.integrator), c.accuracy, worst);
      EXPECT_LT(worst, c.bound) << a.name << " " << PlantIntegratorName(c.integrator);
    }
  }
}

TEST(CvodeReference, DiscreteObserversStayWithinTheirDiscretizationBound) {
  // Held torque; the discrete observers read the reference's exact samples.
  // Bound (momentum_observer.h): the trapezoid adds ≤ Δt²/12·max|ḧ| to the
  // innovation, passed with gain ≤ max_ω |H(jω)|; the force step at 6.000 s
  // falls on a sample and adds nothing. max|ḧ| and max|H| are measured.
  for (const ArmCase& a : kArms) {
    const ReferenceSetup s = PaperReference(a.load(), "config/scenarios/paper_case_a.yaml", false);
    const std::vector<DiscretizationCheck> checks = CompareDiscreteObservers(s, RunReference(s));
    for (std::size_t o = 0; o < checks.size(); ++o) {
      const DiscretizationCheck& d = checks[o];
      std::printf("%s %s: max |r_discrete - r_cvode| = %.2e N·m, bound %.2e (max|h''| %.0f, peak gain %.2f)\n", a.name,
                  s.observers[o].name.c_str(), d.max_difference, d.bound, d.max_hdd, d.peak_gain);
      EXPECT_LT(d.max_difference, d.bound) << a.name << " " << s.observers[o].name;
      EXPECT_GT(d.max_difference, 0.0);
    }
  }
}

}  // namespace
}  // namespace cdi::reference
