/// cdi-bench-auth — the authenticated bus's cost per datagram (messages/auth.h):
/// signing (Signer::Sign: trailer and keyed BLAKE2b tag) and checking
/// (Verifier::Check: tag, permission, replay window) of the datagrams a
/// lockstep step sends, for their real sizes (2-joint rigid arm), N each;
/// prints the median of 5 repeats in ns per datagram, e.g.
///   build/bench/cdi-bench-auth 200000
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cdi/arm_command_t.hpp"
#include "cdi/arm_state_t.hpp"
#include "cdi/ground_truth_t.hpp"
#include "cdi/messages/auth.h"
#include "cdi/messages/wire.h"

namespace {

double Seconds() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

template <typename T>
std::vector<std::uint8_t> Encoded(const T& msg) {
  std::vector<std::uint8_t> b;
  cdi::messages::EncodeSealed(msg, &b);
  b.resize(cdi::messages::SealedSize(msg));
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::max(1000, std::atoi(argv[1])) : 200000;
  std::printf("command: %s %d\n", argv[0], n);
  cdi::messages::KeyRing key;
  key.current.id = 1;
  for (std::size_t i = 0; i < cdi::messages::kKeyBytes; ++i)
    key.current.bytes[i] = static_cast<std::uint8_t>(i * 7 + 1);

  cdi::arm_state_t s{};
  s.num_joints = 2;
  s.q = s.qd = s.theta = s.thetad = s.tau_motor = s.tau_elastic = {0.1, -0.2};
  cdi::arm_command_t c{};
  c.num_joints = 2;
  c.tau = {1.0, 2.0};
  cdi::ground_truth_t g{};
  g.num_joints = 2;
  g.q = g.qd = g.theta = g.thetad = g.tau_motor = g.tau_elastic = g.tau_ext = {0.1, -0.2};
  struct Kind {
    const char* channel;
    const char* sender;
    std::vector<std::uint8_t> bytes;
  };
  std::vector<Kind> kinds = {{"ARM_STATE", "plant", Encoded(s)},
                             {"ARM_COMMAND", "reaction", Encoded(c)},
                             {"GROUND_TRUTH", "plant", Encoded(g)}};
  std::printf("%-14s %6s %12s %12s\n", "datagram", "bytes", "sign [ns]", "check [ns]");
  for (Kind& k : kinds) {
    std::vector<double> sign_ns, check_ns;
    const std::string channel = k.channel;
    for (int rep = 0; rep < 5; ++rep) {
      cdi::messages::Signer signer(key, k.sender, 1000 + static_cast<std::uint64_t>(rep));
      std::vector<std::vector<std::uint8_t>> signed_(static_cast<std::size_t>(n), k.bytes);
      double t0 = Seconds();
      for (auto& d : signed_) signer.Sign(channel, d.data(), d.size());
      sign_ns.push_back((Seconds() - t0) / n * 1e9);
      cdi::messages::Verifier v(key, cdi::messages::Permissions::Defaults(), "", false);
      std::size_t payload = 0, accepted = 0;
      t0 = Seconds();
      for (const auto& d : signed_) {
        accepted += v.Check(channel, d.data(), d.size(), &payload, 0.0) == cdi::messages::AuthResult::kAccepted;
      }
      check_ns.push_back((Seconds() - t0) / n * 1e9);
      if (accepted != static_cast<std::size_t>(n)) {
        std::fprintf(stderr, "cdi-bench-auth: %zu of %d accepted\n", accepted, n);
        return 1;
      }
    }
    std::sort(sign_ns.begin(), sign_ns.end());
    std::sort(check_ns.begin(), check_ns.end());
    std::printf("%-14s %6zu %12.0f %12.0f\n", k.channel, k.bytes.size(), sign_ns[2], check_ns[2]);
  }
  return 0;
}
