/// cdi-bench-sweep — throughput of the in-process sweep engine: simulated
/// plant seconds per wall second on 1 thread and on every core, in one
/// process, run after run alternately (so a drift of the shared VM's speed
/// hits both alike), and the parallel efficiency
///   E = (rate on N threads / rate on 1 thread) / N.
/// Usage: build/bench/cdi-bench-sweep [SWEEP.yaml] [repeats]
///   default: test/integration/micro_sweep.yaml, 3 repeats
#include <algorithm>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "cdi/sweep/sweep_runner.h"

int main(int argc, char** argv) {
  using namespace cdi::sweep;
  const std::string path = argc > 1 ? argv[1] : std::string(CDI_SOURCE_DIR) + "/test/integration/micro_sweep.yaml";
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  try {
    const SweepSpec spec = LoadSweepSpec(path, CDI_SOURCE_DIR);
    std::printf("cdi-bench-sweep %s %d  (sweep '%s', %zu items, %d cores)\n", path.c_str(), repeats, spec.name.c_str(),
                PlanSweep(spec).size(), cores);
    std::printf("%6s %8s %12s %10s %14s\n", "repeat", "threads", "simulated[s]", "wall[s]", "sim s / wall s");
    std::vector<double> one, all, eff;
    for (int r = 0; r < repeats; ++r) {
      for (int jobs : {1, cores}) {
        SweepOptions o;
        o.jobs = jobs;
        const SweepResult res = RunSweep(spec, o);
        const double rate = res.simulated_seconds / res.wall_seconds;
        (jobs == 1 ? one : all).push_back(rate);
        std::printf("%6d %8d %12.0f %10.2f %14.1f\n", r, jobs, res.simulated_seconds, res.wall_seconds, rate);
      }
      eff.push_back(all.back() / one.back() / cores);
    }
    auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    std::printf(
        "median: 1 thread %.1f, %d threads %.1f simulated s per wall s; parallel efficiency %.2f "
        "(per repeat:",
        median(one), cores, median(all), median(eff));
    for (double e : eff) std::printf(" %.2f", e);
    std::printf(")\n");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cdi-bench-sweep: %s\n", e.what());
    return 1;
  }
}
