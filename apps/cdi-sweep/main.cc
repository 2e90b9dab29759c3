/// cdi-sweep — the detection benchmark at scale, in process on all cores.
///
/// Runs a sweep file (config/sweeps/*.yaml; see cdi/sweep/sweep_spec.h and
/// sweep_plan.h): collision runs over arms, model errors, motions, force
/// profiles, points, directions, magnitudes and onsets, each with every
/// sensor profile and every detector at every threshold scale side by side,
/// and collision-free runs for false alarms per hour; the real Simbody plant,
/// sensors, tracking controller and observers (cdi::sim), no LCM. Writes
///   DIR/rows.csv                 one row per run × sensor × detector × scale
///   DIR/rows-<i>-of-<N>.csv      the same for shard i of N (--shard i/N)
///   DIR/thresholds/*.yaml        the calibrated bands (unsharded, or shard 0)
///   DIR/run-<i>-of-<N>.txt       what ran: runs, simulated and wall time
/// `cdi-run sweep` turns rows into report.md, summary.json and plots; it also
/// merges shards (same summary, bit for bit, as one unsharded run).
///
///   cdi-sweep config/sweeps/quick.yaml --out out/sweep [--jobs 2] [--shard 0/4]
///   cdi-sweep SWEEP --emit-case ITEM:SENSOR --out DIR   one case as config files
///       for the LCM processes, plus its in-process trace (expected.csv)
/// Every file is written the one way outputs are (cdi/common/atomic_file.h):
/// an existing one is replaced whole and the tool says `replacing PATH`; an
/// --emit-case file that is one of the case's inputs is refused.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "app_main.h"
#include "cdi/common/atomic_file.h"
#include "cdi/common/interrupt.h"
#include "cdi/observer/threshold_identity.h"
#include "cdi/sweep/sweep_plan.h"
#include "cdi/sweep/sweep_runner.h"
#include "cdi_git_commit.h"
#include "identity.h"
#include "inputs.h"

namespace {

using namespace cdi::apps;
using namespace cdi::common;
using namespace cdi::model;
using namespace cdi::observer;
using namespace cdi::plant;
using namespace cdi::sim;
using namespace cdi::sweep;

std::string Clock(double s) {
  char b[32];
  if (s < 0 || !std::isfinite(s)) return "?";
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600) {
    std::snprintf(b, sizeof b, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  } else {
    std::snprintf(b, sizeof b, "%ldm%02lds", t / 60, t % 60);
  }
  return b;
}

std::string ThresholdName(const SweepSpec& spec, std::size_t a, std::size_t e, std::size_t s, std::size_t d) {
  return spec.arms[a].name + "_" + spec.model_errors[e].name + "_" + spec.sensors[s].name + "_" +
         spec.detectors[d].name + ".yaml";
}

// A sweep input's name in the manifest: its path relative to --root, or its
// absolute path for a file outside it, so that shards run from checkouts in
// different folders, or from different working directories, agree. Both are
// made absolute first: a relative path and an absolute root have no
// relative path between them.
std::string ManifestPath(const std::string& file, std::string root) {
  namespace fs = std::filesystem;
  const fs::path path = fs::absolute(fs::path(file)).lexically_normal();
  while (root.size() > 1 && root.back() == '/') root.pop_back();
  if (!root.empty()) {
    const fs::path relative = path.lexically_relative(fs::absolute(fs::path(root)).lexically_normal());
    if (!relative.empty() && *relative.begin() != "..") return relative.generic_string();
  }
  return path.generic_string();
}

// The folder's manifest: which sweep wrote it (its file's hash, name, seed,
// shard count), with which code (version and git commit, "unknown" for a
// source tree without git) and from which inputs (a hash over every file the
// sweep reads: the sweep file, each arm's file, URDF, extended files and
// controller, the sensors, the detectors; then one line "input_file HASH
// PATH" per file, so that a refusal names the files that differ). Every
// shard writes the same text; a folder holding another sweep's files is
// refused unless --force clears them (a new sweep's rows.csv beside an old
// sweep's shards merged into the old summary), and the merge refuses a shard
// of other code or inputs.
std::string ManifestText(const SweepSpec& spec, const std::string& sweep_path, const std::string& root, int shards) {
  auto contents = [](const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw std::runtime_error(path + ": cannot read it again for the sweep's manifest");
    std::stringstream bytes;
    bytes << f.rdbuf();
    return bytes.str();
  };
  std::vector<std::string> files;
  auto add = [&files](const std::string& file) {
    if (std::find(files.begin(), files.end(), file) == files.end()) files.push_back(file);
  };
  for (const std::string& file : spec.input_files) add(file);
  for (const SweepArm& arm : spec.arms) {
    // As LoadSweepSpec resolved it.
    const std::string file = arm.file.empty() || arm.file[0] == '/' || root.empty() ? arm.file : root + "/" + arm.file;
    for (const std::string& f : ArmFiles(file, arm.arm)) add(f);
  }
  std::string inputs;  // each file's length and bytes, in the order above
  std::string per_file;
  for (const std::string& file : files) {
    const std::string bytes = contents(file);
    inputs += std::to_string(bytes.size()) + "\n" + bytes;
    per_file += "input_file " + ParameterHash(bytes) + " " + ManifestPath(file, root) + "\n";
  }
  std::ostringstream m;
  m << "sweep_file_hash " << ParameterHash(contents(sweep_path)) << "\nsweep_name " << spec.name << "\nseed "
    << spec.seed << "\nshards " << shards << "\ncode_version " << CDI_VERSION << "\ncode_commit " << CDI_GIT_COMMIT
    << "\ninputs " << files.size() << "\ninputs_hash " << ParameterHash(inputs) << "\n"
    << per_file;
  return m.str();
}

// The manifest's lines of `key` (each "key value"), newline-terminated.
std::string ManifestLines(const std::string& manifest, const std::string& key) {
  std::istringstream in(manifest);
  std::string out;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key + " ", 0) == 0) out += line + "\n";
  }
  return out;
}

// The files whose input_file hash differs between two manifests, or that
// only one names ("" if none).
std::string ChangedInputs(const std::string& have, const std::string& want) {
  auto files = [](const std::string& manifest) {
    std::map<std::string, std::string> hashes;  // path -> hash
    std::istringstream in(ManifestLines(manifest, "input_file"));
    for (std::string line; std::getline(in, line);) {
      const std::size_t space = line.find(' ', 11);
      if (space != std::string::npos) hashes[line.substr(space + 1)] = line.substr(11, space - 11);
    }
    return hashes;
  };
  const auto a = files(have), b = files(want);
  std::string changed;
  for (const auto& [path, hash] : b) {
    const auto it = a.find(path);
    if (it == a.end() || it->second != hash) changed += (changed.empty() ? "" : ", ") + path;
  }
  for (const auto& [path, hash] : a) {
    if (b.count(path) == 0) changed += (changed.empty() ? "" : ", ") + path;
  }
  return changed;
}

// The manifest's value of `key` (its line "key value").
std::string ManifestValue(const std::string& manifest, const std::string& key) {
  std::istringstream in(manifest);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key + " ", 0) == 0) return line.substr(key.size() + 1);
  }
  return "";
}

// The files cdi wrote into a sweep folder, the only ones --force removes:
// cdi-sweep's own (manifest.txt, rows.csv, rows-<i>-of-<N>.csv,
// run-<i>-of-<N>.txt, thresholds/) and the names outputs.txt lists (what
// cdi-run sweep wrote there: summary, conditions, report, plots; one plain
// file name a line, python/cdi_tools/sweep.py record_outputs). A file of any
// other name, a user's plot or notes, is neither a reason to refuse the
// folder nor removed.
class SweepFiles {
 public:
  explicit SweepFiles(const std::string& out) {
    std::ifstream f(out + "/" + kOutputsFile);
    for (std::string line; std::getline(f, line);) {
      if (!line.empty() && line.find('/') == std::string::npos && line != "." && line != "..") listed_.insert(line);
    }
  }
  bool Contains(const std::string& name) const {
    static const std::regex shard_file(R"((rows-[0-9]+-of-[0-9]+\.csv)|(run-[0-9]+-of-[0-9]+\.txt))");
    return name == "manifest.txt" || name == "rows.csv" || name == "thresholds" || name == kOutputsFile ||
           std::regex_match(name, shard_file) || listed_.count(name) != 0;
  }
  static constexpr const char* kOutputsFile = "outputs.txt";

 private:
  std::set<std::string> listed_;
};

void ClaimFolder(const std::string& out, const std::string& manifest, bool force) {
  namespace fs = std::filesystem;
  const std::string path = out + "/manifest.txt";
  std::ifstream f(path);
  std::stringstream have;
  if (f) have << f.rdbuf();
  const SweepFiles written(out);
  bool used = false;
  for (const auto& e : fs::directory_iterator(out)) used = used || written.Contains(e.path().filename().string());
  if (f && have.str() == manifest) return;  // another shard of this very sweep
  if (used && !force) {
    const std::string changed = f ? ChangedInputs(have.str(), manifest) : "";
    throw std::invalid_argument(out + ": holds " +
                                (f ? "another sweep's files (manifest.txt: " + have.str() + ")"
                                   : std::string("sweep files without a manifest.txt")) +
                                ": expected an empty folder or one of this sweep (" + manifest + ")" +
                                (changed.empty() ? "" : "; input files that differ: " + changed) +
                                "; give --force to clear that sweep's files");
  }
  if (used) {
    for (const auto& e : fs::directory_iterator(out)) {
      if (written.Contains(e.path().filename().string())) fs::remove_all(e.path());
    }
    std::fprintf(stderr, "cdi-sweep: --force: cleared the sweep files of %s (only those cdi wrote)\n", out.c_str());
  }
  WriteFileAtomically(path, manifest);
}

// One collision case for one sensor as the files cdi-plant, cdi-reaction and
// cdi-observer read, and the in-process trace of exactly those files.
int EmitCase(const SweepSpec& spec, const std::string& root, const std::string& which, const std::string& out,
             int jobs) {
  const auto colon = which.find(':');
  if (colon == std::string::npos) throw std::invalid_argument("--emit-case '" + which + "': expected ITEM:SENSOR");
  const auto item =
      static_cast<std::size_t>(ParseInteger("--emit-case '" + which + "' ITEM", which.substr(0, colon), 0, 1L << 40));
  const int sensor =
      static_cast<int>(ParseInteger("--emit-case '" + which + "' SENSOR", which.substr(colon + 1), 0, 1 << 20));
  const std::vector<SweepItem> plan = PlanSweep(spec);
  if (item >= plan.size() || plan[item].kind != SweepItem::Kind::kCollision) {
    throw std::invalid_argument("--emit-case: item " + std::to_string(item) + " is not a collision case of " +
                                spec.file + " (it has " + std::to_string(plan.size()) + " items)");
  }
  if (sensor < 0 || sensor >= static_cast<int>(spec.sensors.size())) {
    throw std::invalid_argument("--emit-case: sensor " + std::to_string(sensor) + " out of range");
  }
  const SweepItem& it = plan[item];
  std::filesystem::create_directories(out);
  ClosedLoopSetup setup = ItemSetup(spec, it, sensor);
  // Every file written here is refused if it is one the case is made from.
  std::vector<std::string> inputs = ArmFiles(root + "/" + spec.arms[static_cast<std::size_t>(it.arm)].file, setup.arm);
  inputs.push_back(spec.file);
  for (const SweepSensor& ss : spec.sensors) inputs.push_back(root + "/" + ss.file);
  const std::string scenario_path = out + "/scenario.yaml", case_path = out + "/case.txt",
                    expected_path = out + "/expected.csv";
  for (const std::string* p : {&scenario_path, &case_path, &expected_path}) RefuseSameFiles(*p, inputs);
  const SweepThresholds th = CalibrateSweep(spec, jobs, nullptr);
  SaveScenario(setup.scenario, scenario_path, "sweep " + spec.name + ", item " + std::to_string(item), "cdi-sweep");
  setup.scenario = LoadScenario(scenario_path, setup.arm);
  std::ostringstream info;
  info << std::setprecision(17);
  info << "arm " << root << "/" << spec.arms[static_cast<std::size_t>(it.arm)].file << "\n";
  info << "sensor " << root << "/" << spec.sensors[static_cast<std::size_t>(sensor)].file << "\n";
  info << "seed " << setup.seed << "\n";
  info << "integrator " << PlantIntegratorName(spec.plant.integrator) << "\n";
  info << "accuracy " << spec.plant.accuracy << "\n";
  info << "duration " << it.duration << "\n";
  info << "isolation " << spec.isolation.refine_persistence_samples << " " << spec.isolation.episode_gap_samples
       << "\n";  // cdi-observer --isolation-persistence, --episode-gap
  for (std::size_t d = 0; d < setup.observers.size(); ++d) {
    const std::string o = out + "/observer_" + setup.observers[d].name + ".yaml";
    const std::string t = out + "/threshold_" + setup.observers[d].name + ".yaml";
    RefuseSameFiles(o, inputs);
    RefuseSameFiles(t, inputs);
    SaveObserverConfig(setup.observers[d], o, "sweep detector with the case's model error", "cdi-sweep");
    setup.observers[d] = LoadObserverConfig(o, setup.arm.num_joints());
    Threshold stamped = th[static_cast<std::size_t>(it.arm)][static_cast<std::size_t>(it.model_error)]
                          [static_cast<std::size_t>(sensor)][d];
    const SweepSensor& ss = spec.sensors[static_cast<std::size_t>(sensor)];
    stamped.identity = MakeThresholdIdentity(setup.observers[d], setup.arm, ss.name, SensorParameterText(ss.profile),
                                             setup.plant.control_period);
    SaveThreshold(stamped, t, "sweep " + spec.name, "cdi-sweep");
    setup.thresholds.push_back(LoadThreshold(t, setup.arm.num_joints()));
    info << "observer " << o << " " << t << "\n";
  }
  WriteFileAtomically(case_path, info.str(), "cdi-sweep");
  const ClosedLoopTrace tr = RunClosedLoop(setup);
  AtomicFile f(expected_path, "cdi-sweep");  // each write checked, fsync, rename (atomic_file.h)
  char cell[64];
  auto put = [&](const char* format, auto value) {
    const int len = std::snprintf(cell, sizeof cell, format, value);
    f.Write(cell, static_cast<std::size_t>(len));
  };
  const int n = setup.arm.num_joints();
  f.Write("step,observer");
  for (const char* column : {"r", "lower", "upper"}) {
    for (int j = 1; j <= n; ++j) {
      f.Write(",");
      f.Write(column);
      put("%d", j);
    }
  }
  f.Write(",collision_link\n");
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    for (std::size_t d = 0; d < tr.observers.size(); ++d) {
      const ObserverTrace& o = tr.observers[d];
      put("%zu,", k);
      f.Write(setup.observers[d].name);
      for (const JointVector* v : {&o.r[k], &o.lower[k], &o.upper[k]}) {
        for (int j = 0; j < n; ++j) put(",%.17g", (*v)[j]);
      }
      put(",%d\n", o.collision_link[k].value_or(-1) + 1);  // 0: none latched
    }
  }
  f.Commit();
  std::printf("cdi-sweep: wrote case %zu (sensor %s) to %s\n", item,
              spec.sensors[static_cast<std::size_t>(sensor)].name.c_str(), out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string sweep_path, out, shard = "0/1", emit, root = CDI_SOURCE_DIR;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool quiet = false, force = false;
  CLI::App app{"cdi-sweep: the detection benchmark at scale, in process on all cores"};
  app.footer(cdi::common::ExitCodeHelp());
  app.set_version_flag("--version", std::string("cdi-sweep ") + CDI_VERSION);
  app.add_option("sweep", sweep_path, "sweep file (YAML)")->required()->check(CLI::ExistingFile);
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--shard", shard, "run part i of N (i/N, 0-based)");
  app.add_option("--jobs", jobs, "worker threads (default: all cores)")->check(cdi::apps::IntegerIn(1, 1024, ""));
  app.add_option("--root", root, "folder the sweep file's relative config paths start from")->capture_default_str();
  app.add_option("--emit-case", emit, "ITEM:SENSOR: write one collision case as config files and its in-process trace");
  app.add_flag("--quiet", quiet, "no progress line");
  app.add_flag("--force", force, "clear another sweep's files from --out first (default: refuse such a folder)");
  CDI_PARSE(app, argc, argv);
  cdi::common::InstallInterruptHandler("cdi-sweep");
  try {
    const SweepSpec spec = LoadSweepSpec(sweep_path, root);
    if (!emit.empty()) return EmitCase(spec, root, emit, out, jobs);
    SweepOptions opt;
    opt.jobs = jobs;
    const auto slash = shard.find('/');
    if (slash == std::string::npos) throw std::invalid_argument("--shard: value '" + shard + "': expected i/N");
    opt.shard_count = static_cast<int>(ParseInteger("--shard '" + shard + "' N", shard.substr(slash + 1), 1, 100000));
    opt.shard_index =
        static_cast<int>(ParseInteger("--shard '" + shard + "' i", shard.substr(0, slash), 0, opt.shard_count - 1));
    const bool tty = isatty(2) != 0;
    double last_line = -1e9;
    opt.progress = [&](const SweepProgress& p) {
      if (quiet) return;
      const bool end = p.done == p.total && p.wall_seconds > 0;
      if (!tty && !end && p.wall_seconds - last_line < 10.0) return;  // a line every 10 s in logs
      last_line = p.wall_seconds;
      const double rate = p.wall_seconds > 0 ? p.simulated_seconds / p.wall_seconds : 0.0;
      const double eta = rate > 0 && p.simulated_seconds > 0 ? (p.planned_seconds - p.simulated_seconds) / rate : -1;
      std::fprintf(stderr, "%scdi-sweep: %zu/%zu runs, %.2f h simulated, %.1fx real time, elapsed %s, ETA %s%s",
                   tty ? "\r" : "", p.done, p.total, p.simulated_seconds / 3600.0, rate, Clock(p.wall_seconds).c_str(),
                   end ? "0m00s" : Clock(eta).c_str(), tty && !end ? "   " : "\n");
    };
    std::filesystem::create_directories(out);
    const std::string manifest = ManifestText(spec, sweep_path, root, opt.shard_count);
    ClaimFolder(out, manifest, force);
    const SweepResult r = RunSweep(spec, opt);
    const bool whole = opt.shard_count == 1;
    const std::string tag = std::to_string(opt.shard_index) + "-of-" + std::to_string(opt.shard_count);
    WriteRowsCsv(spec, r.rows, out + (whole ? "/rows.csv" : "/rows-" + tag + ".csv"), "cdi-sweep");
    if (opt.shard_index == 0) {
      std::filesystem::create_directories(out + "/thresholds");
      for (std::size_t a = 0; a < spec.arms.size(); ++a)
        for (std::size_t e = 0; e < spec.model_errors.size(); ++e)
          for (std::size_t s = 0; s < spec.sensors.size(); ++s)
            for (std::size_t d = 0; d < spec.detectors.size(); ++d)
              for (std::size_t t = 0; t < r.target_thresholds.size(); ++t) {
                // The first target under the plain name; the axis's other rates with theirs.
                Threshold stamped = r.target_thresholds[t][a][e][s][d];
                stamped.identity = MakeThresholdIdentity(
                    ItemDetectors(spec, static_cast<int>(a), static_cast<int>(e), static_cast<int>(s))[d],
                    spec.arms[a].arm, spec.sensors[s].name, SensorParameterText(spec.sensors[s].profile),
                    spec.plant.control_period);
                std::string name = ThresholdName(spec, a, e, s, d);
                if (t > 0) {
                  std::ostringstream rate;
                  rate << spec.target_rates_per_hour[t];
                  name = name.substr(0, name.size() - 5) + "_target_" + rate.str() + "_per_h.yaml";
                }
                SaveThreshold(stamped, out + "/thresholds/" + name, "sweep " + spec.name + " calibration", "cdi-sweep");
              }
    }
    std::ostringstream info;
    info << "sweep " << spec.name << " (" << sweep_path << ")\nshard " << opt.shard_index << "/" << opt.shard_count
         << "\njobs " << opt.jobs << "\nrows " << r.rows.size() << "\nsimulated_s " << r.simulated_seconds
         << "\nwall_s " << r.wall_seconds << "\ncalibration_simulated_s " << r.calibration_simulated_seconds
         << "\ncalibration_wall_s " << r.calibration_wall_seconds;
    for (const char* key : {"code_version", "code_commit", "inputs_hash"}) {
      info << "\n" << key << " " << ManifestValue(manifest, key);
    }
    info << "\nmanifest " << ParameterHash(manifest) << "\n" << ManifestLines(manifest, "input_file");
    WriteFileAtomically(out + "/run-" + tag + ".txt", info.str(), "cdi-sweep");
    std::printf(
        "cdi-sweep: %s shard %d/%d: %zu rows, %.2f h simulated in %.1f s wall on %d threads "
        "(%.1f simulated s per wall s)\n",
        spec.name.c_str(), opt.shard_index, opt.shard_count, r.rows.size(), r.simulated_seconds / 3600.0,
        r.wall_seconds, opt.jobs, r.simulated_seconds / r.wall_seconds);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cdi-sweep: %s\n", e.what());
    return 1;
  }
}
