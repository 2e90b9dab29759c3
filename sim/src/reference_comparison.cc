#include "cdi/sim/reference_comparison.h"

#include <complex>
#include <stdexcept>

#include "cdi/observer/momentum_observer.h"

namespace cdi::sim {

using model::JointVector;
using model::MeasuredState;
using observer::MomentumObserver;
using observer::ObserverConfig;
using observer::ObserverGains;
using reference::ReferenceResult;
using reference::ReferenceSample;
using reference::ReferenceSetup;

double MaxAngleDifference(const ClosedLoopTrace& plant, const ReferenceResult& ref) {
  if (plant.q.size() != ref.samples.size()) {
    throw std::invalid_argument("MaxAngleDifference: expected equally many samples");
  }
  double worst = 0.0;
  for (std::size_t k = 0; k < plant.q.size(); ++k) {
    worst = std::max(worst, (plant.q[k] - ref.samples[k].q).cwiseAbs().maxCoeff());
  }
  return worst;
}

std::vector<DiscretizationCheck> CompareDiscreteObservers(const ReferenceSetup& setup, const ReferenceResult& ref) {
  const double dt = setup.control_period;
  std::vector<DiscretizationCheck> out;
  for (std::size_t o = 0; o < setup.observers.size(); ++o) {
    const ObserverConfig& c = setup.observers[o];
    MomentumObserver obs(c.Model(setup.arm), c.gains, c.friction_compensation, dt);
    DiscretizationCheck d;
    JointVector h0, h1, h2;
    for (std::size_t k = 0; k < ref.samples.size(); ++k) {
      const ReferenceSample& x = ref.samples[k];
      MeasuredState m;
      m.time = x.t;
      m.q = x.q;
      m.qd = x.qd;
      m.theta = x.theta;
      m.thetad = x.thetad;
      m.tau_motor = m.tau_elastic = x.tau;
      d.max_difference = std::max(d.max_difference, (obs.Update(m) - x.r[o]).cwiseAbs().maxCoeff());
      h0 = h1;
      h1 = h2;
      h2 = obs.KnownForce(m);
      if (k >= 2) {
        d.max_hdd = std::max(d.max_hdd, ((h2 - 2 * h1 + h0) / (dt * dt)).cwiseAbs().maxCoeff());
      }
    }
    const ObserverGains& g = c.gains;
    for (Eigen::Index i = 0; i < g.k1.size(); ++i) {
      for (double w = 0.01; w < 1e5; w *= 1.01) {
        const std::complex<double> s(0.0, w);
        d.peak_gain =
            std::max(d.peak_gain, std::abs((g.k1[i] * s + g.k2[i]) / (s * s + (g.k1[i] + g.k3[i]) * s + g.k2[i])));
      }
    }
    d.bound = d.peak_gain * dt * dt / 12.0 * d.max_hdd;
    out.push_back(d);
  }
  return out;
}

}  // namespace cdi::sim
