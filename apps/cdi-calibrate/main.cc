/// cdi-calibrate — writes a dynamic-threshold file (paper eq. 15) from
/// collision-free closed-loop runs of the real Simbody plant and tracking
/// controller, in process, at several speeds and noise seeds
/// (see cdi/sim/calibration.h for the fit). Use seeds that differ from the
/// evaluation's.
///   cdi-calibrate --arm A --observer O --sensor S --out th.yaml
///                 [--speeds 0.5 1 2 3] [--seeds 101 102] [--table-speed 2]
#include <CLI/CLI.hpp>

#include <cstdio>
#include <sstream>

#include "cdi/sim/calibration.h"

int main(int argc, char** argv) {
  using namespace cdi;
  std::string arm_path = "config/arms/rigid_2link.yaml", observer = "config/observers/second_order.yaml";
  std::string sensor = "config/sensors/ideal.yaml", controller = "config/controllers/tracking.yaml", out;
  std::string mode = "widened";
  CalibrationSpec spec;
  CLI::App app{"cdi-calibrate: dynamic threshold from collision-free runs"};
  app.set_version_flag("--version", std::string("cdi-calibrate ") + CDI_VERSION);
  app.add_option("--arm", arm_path, "arm YAML")->check(CLI::ExistingFile);
  app.add_option("--observer", observer, "observer YAML")->check(CLI::ExistingFile);
  app.add_option("--sensor", sensor, "sensor profile YAML")->check(CLI::ExistingFile);
  app.add_option("--controller", controller, "controller YAML")->check(CLI::ExistingFile);
  app.add_option("--out", out, "threshold file to write")->required();
  app.add_option("--mode", mode, "band: widened | shifted")->check(CLI::IsMember({"widened", "shifted"}));
  app.add_option("--speeds", spec.speeds, "joint speeds of the runs [rad/s]");
  app.add_option("--seeds", spec.seeds, "sensor noise seeds");
  app.add_option("--duration", spec.duration, "per run [s]")->check(CLI::Range(1.0, 1e4));
  app.add_option("--settle", spec.settle, "start-up skipped [s]")->check(CLI::Range(0.0, 100.0));
  app.add_option("--margin", spec.margin, "relative margin on K5")->check(CLI::Range(0.0, 10.0));
  app.add_option("--margin-abs", spec.margin_abs, "absolute margin on K5 [N·m]")->check(CLI::Range(0.0, 100.0));
  app.add_option("--table-speed", spec.table_speed, "> 0: r0 table along the run at this speed [rad/s]");
  app.add_option("--target-rate", spec.target_rate_per_hour,
                 "> 0: threshold for this false-alarm rate [1/h] (Gumbel fit of 1 s block maxima) instead of the margins")
      ->check(CLI::Range(0.0, 1e6));
  CLI11_PARSE(app, argc, argv);
  spec.mode = mode == "shifted" ? BandMode::kShifted : BandMode::kWidened;
  try {
    ClosedLoopSetup s;
    s.arm = LoadArmModel(arm_path);
    s.sensor = LoadSensorProfile(sensor);
    s.tracking = LoadTrackingGains(controller, s.arm.num_joints());
    s.observers = {LoadObserverConfig(observer, s.arm.num_joints())};
    const Threshold th = Calibrate(s, 0, spec);
    std::ostringstream c;
    c << "arm " << arm_path << ", observer " << observer << ", sensor " << sensor << "\nspeeds";
    for (double v : spec.speeds) c << " " << v;
    c << " rad/s, seeds";
    for (auto sd : spec.seeds) c << " " << sd;
    c << ", " << spec.duration << " s each, settle " << spec.settle << " s, margin " << spec.margin
      << " + " << spec.margin_abs << " N·m, table speed " << spec.table_speed;
    SaveThreshold(th, out, c.str());
    std::printf("cdi-calibrate: wrote %s (mode %s, K5 =", out.c_str(), BandModeName(th.mode));
    for (Eigen::Index i = 0; i < th.k5.size(); ++i) std::printf(" %.4g", th.k5[i]);
    std::printf(" N·m)\n");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cdi-calibrate: %s\n", e.what());
    return 1;
  }
}
