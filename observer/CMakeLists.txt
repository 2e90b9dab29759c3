# cdi::observer — momentum observers (first and second order, and the
# sliding-mode and Kalman peers), the position-based GLR, dynamic
# threshold, contact/collision and isolation. Eigen + cdi::model; no Simbody,
# no LCM.
cdi_add_library(observer
  SOURCES src/momentum_observer.cc src/threshold.cc src/collision_detector.cc
          src/observer_config.cc src/momentum_glr.cc src/residual_detector.cc src/monitor.cc
          src/sliding_mode_observer.cc src/kalman_momentum_observer.cc src/threshold_identity.cc
  PUBLIC_DEPS cdi::model cdi::common)

cdi_add_test(observer_test
  SOURCES test/momentum_observer_test.cc test/threshold_detector_test.cc test/momentum_glr_test.cc
          test/peer_observers_test.cc test/monitor_test.cc
  DEPS cdi::observer)
