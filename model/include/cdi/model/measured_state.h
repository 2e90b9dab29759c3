#pragma once
/// @file
/// The arm state as the controller and the observer receive it (after the
/// sensor model): one sample per control step.

#include "cdi/model/types.h"

namespace cdi::model {

struct MeasuredState {
  long step = 0;            ///< control step index k
  double time = 0.0;        ///< t = k·Δt [s]
  JointVector q;            ///< link angles [rad]
  JointVector qd;           ///< link velocities [rad/s]
  JointVector theta;        ///< motor angles, link side [rad]; rigid: = q
  JointVector thetad;       ///< motor velocities [rad/s]; rigid: = qd
  JointVector tau_motor;    ///< motor torque applied over the previous period [N·m]
  JointVector tau_elastic;  ///< K(θ − q) from the encoders [N·m]; rigid: = tau_motor
};

}  // namespace cdi::model
