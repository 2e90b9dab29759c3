#include "cdi/common/interrupt.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

#include "cdi/common/exit_codes.h"

namespace cdi::common {
namespace {

constexpr std::size_t kPathBytes = 4096;
constexpr std::size_t kNameBytes = 64;

// A slot: 0 free, 1 being written or cleared, 2 holds a path the handler removes.
struct Slot {
  std::atomic<int> state{0};
  char path[kPathBytes] = {};
};
Slot g_slots[TemporaryRegistration::kMaxTemporaries];

std::atomic<int> g_signal{0};
std::atomic<bool> g_graceful{false};
std::atomic<bool> g_installed{false};
char g_program[kNameBytes] = "cdi";

void WriteAll(const char* s) {
  std::size_t n = std::strlen(s);
  while (n > 0) {
    const ssize_t w = ::write(STDERR_FILENO, s, n);
    if (w <= 0) return;
    s += w;
    n -= static_cast<std::size_t>(w);
  }
}

extern "C" void OnInterrupt(int signo) {
  int expected = 0;
  g_signal.compare_exchange_strong(expected, signo);
  if (g_graceful.load()) return;
  for (Slot& s : g_slots) {
    if (s.state.load() == 2) ::unlink(s.path);
  }
  WriteAll(g_program);
  WriteAll(": interrupted by ");
  WriteAll(SignalName(signo));
  WriteAll("\n");
  ::_exit(ToInt(ExitCode::kInterrupted));
}

}  // namespace

void InstallInterruptHandler(const char* program) {
  if (program != nullptr) {
    std::strncpy(g_program, program, kNameBytes - 1);
    g_program[kNameBytes - 1] = '\0';
  }
  if (g_installed.exchange(true)) return;
  struct sigaction sa {};
  sa.sa_handler = OnInterrupt;
  sigemptyset(&sa.sa_mask);
  sigaddset(&sa.sa_mask, SIGINT);
  sigaddset(&sa.sa_mask, SIGTERM);
  sa.sa_flags = SA_RESTART;
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

void SetGracefulStop(bool graceful) { g_graceful.store(graceful); }

int InterruptSignal() { return g_signal.load(); }

const char* SignalName(int signo) {
  switch (signo) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "signal";
  }
}

std::string InterruptedMessage(const std::string& program, int signo) {
  return program + ": interrupted by " + SignalName(signo);
}

TemporaryRegistration::TemporaryRegistration(const std::string& path) { Reset(path); }

TemporaryRegistration::~TemporaryRegistration() { Release(); }

void TemporaryRegistration::Release() {
  if (slot_ < 0) return;
  g_slots[slot_].state.store(1);
  g_slots[slot_].path[0] = '\0';
  g_slots[slot_].state.store(0);
  slot_ = -1;
}

void TemporaryRegistration::Reset(const std::string& path) {
  Release();
  if (path.empty() || path.size() >= kPathBytes) return;
  for (int i = 0; i < kMaxTemporaries; ++i) {
    int expected = 0;
    if (!g_slots[i].state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
    g_slots[i].state.store(2);
    slot_ = i;
    return;
  }
}

}  // namespace cdi::common
