#include "cdi/observer/residual_detector.h"

namespace cdi::observer {

using model::Arm;
using model::JointVector;
using model::MeasuredState;

namespace {

using Algorithm = std::variant<MomentumObserver, MomentumGlr, SlidingModeObserver, KalmanMomentumObserver>;

Algorithm MakeAlgorithm(const ObserverConfig& c, const Arm& model, double period) {
  switch (c.gains.kind) {
    case ObserverKind::kMomentumGlr:
      return Algorithm(std::in_place_type<MomentumGlr>, model, c.glr, c.friction_compensation, period);
    case ObserverKind::kSlidingMode:
      return Algorithm(std::in_place_type<SlidingModeObserver>, model, c.sliding, c.friction_compensation);
    case ObserverKind::kKalman:
      return Algorithm(std::in_place_type<KalmanMomentumObserver>, model, c.kalman, c.friction_compensation);
    default:
      return Algorithm(std::in_place_type<MomentumObserver>, model, c.gains, c.friction_compensation, period);
  }
}

// The GLR's residual is its estimate θ̂; every other family's is its residual.
const JointVector& Residual(const MomentumGlr& glr) { return glr.estimate(); }
template <typename Observer>
const JointVector& Residual(const Observer& observer) {
  return observer.residual();
}

}  // namespace

ResidualDetector::ResidualDetector(const ObserverConfig& c, const Arm& nominal_arm, double period)
    : model_(c.Model(nominal_arm)),
      kind_(c.gains.kind),
      algorithm_(MakeAlgorithm(c, model_, period)),
      ones_(JointVector::Ones(nominal_arm.num_joints())) {}

void ResidualDetector::Reset(const MeasuredState& x) {
  std::visit([&x](auto& a) { a.Reset(x); }, algorithm_);
}

const JointVector& ResidualDetector::Update(const MeasuredState& x) {
  return std::visit(
      [&x](auto& a) -> const JointVector& {
        a.Update(x);
        return Residual(a);
      },
      algorithm_);
}

const JointVector& ResidualDetector::residual() const {
  return std::visit([](const auto& a) -> const JointVector& { return Residual(a); }, algorithm_);
}

double ResidualDetector::statistic() const {
  const MomentumGlr* glr = std::get_if<MomentumGlr>(&algorithm_);
  return glr != nullptr ? glr->statistic() : 0.0;
}

const JointVector& ResidualDetector::band_scale() const {
  const MomentumGlr* glr = std::get_if<MomentumGlr>(&algorithm_);
  return glr != nullptr ? glr->estimate_std() : ones_;
}

}  // namespace cdi::observer
