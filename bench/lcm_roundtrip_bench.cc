/// cdi-bench-lcm — LCM round trip between two processes on this machine:
/// the parent publishes an arm_command_t-sized PING, a forked child answers
/// each with a PONG, N times; prints median, p99 and max round-trip time.
/// Run inside a private network namespace (scripts/in-netns.sh), e.g.
///   scripts/in-netns.sh build/bench/cdi-bench-lcm 20000
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

namespace {
const char* kUrl = "udpm://239.255.76.67:17799?ttl=0";

struct Echo {
  lcm::LCM* lcm;
  void On(const lcm::ReceiveBuffer* b, const std::string&) { lcm->publish("PONG", b->data, b->data_size); }
};
struct Waiter {
  bool got = false;
  void On(const lcm::ReceiveBuffer*, const std::string&) { got = true; }
};
}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 20000;
  std::printf("command: %s %d (URL %s)\n", argv[0], n, kUrl);
  const pid_t child = fork();
  if (child == 0) {
    lcm::LCM l(kUrl);
    Echo e{&l};
    l.subscribe("PING", &Echo::On, &e)->setQueueCapacity(10000);
    while (l.handleTimeout(2000) > 0) {
    }
    return 0;
  }
  lcm::LCM l(kUrl);
  Waiter w;
  l.subscribe("PONG", &Waiter::On, &w)->setQueueCapacity(10000);
  std::vector<unsigned char> payload(60, 7);
  // Handshake: ping until the child answers (no sleeps).
  for (int i = 0; i < 1000 && !w.got; ++i) {
    l.publish("PING", payload.data(), static_cast<unsigned>(payload.size()));
    l.handleTimeout(10);
  }
  while (l.handleTimeout(50) > 0) {
  }
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    w.got = false;
    const auto t0 = std::chrono::steady_clock::now();
    l.publish("PING", payload.data(), static_cast<unsigned>(payload.size()));
    while (!w.got) {
      if (l.handleTimeout(1000) <= 0) break;
    }
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(us.begin(), us.end());
  std::printf("LCM round trip (2 processes, %zu samples): median %.1f us, p99 %.1f us, max %.1f us\n", us.size(),
              us[us.size() / 2], us[us.size() * 99 / 100], us.back());
  kill(child, SIGTERM);
  waitpid(child, nullptr, 0);
  return 0;
}
