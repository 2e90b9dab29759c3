#include "cdi/faults/fault_injector.h"

#include <utility>

namespace cdi::faults {

std::uint64_t Fnv1a64(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

std::uint64_t Mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

FaultInjector::FaultInjector(FaultPlan plan, std::string process)
    : plan_(std::move(plan)), process_(std::move(process)) {}

int FaultInjector::AddLink(const std::string& base_channel) {
  Link l;
  l.faults = plan_.For(process_, base_channel);
  l.key = Mix64(Mix64(plan_.seed) ^ Fnv1a64(process_) ^ Mix64(Fnv1a64(base_channel)));
  links_.push_back(l);
  return static_cast<int>(links_.size()) - 1;
}

double FaultInjector::Uniform(const Link& l, std::uint64_t draw) const {
  const std::uint64_t h = Mix64(l.key ^ Mix64(l.n * 16 + draw));
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);  // [0, 1), 53 bits
}

FaultDecision FaultInjector::Decide(int link) {
  Link& l = links_[static_cast<std::size_t>(link)];
  FaultDecision d;
  ++l.n;
  const LinkFaults& f = l.faults;
  if (!f.Any()) return d;
  // Gilbert–Elliott: the state moves first, then the datagram meets it.
  if (f.burst_enter > 0) l.bad = l.bad ? Uniform(l, 0) >= f.burst_exit : Uniform(l, 0) < f.burst_enter;
  if (Uniform(l, 1) < f.drop || (l.bad && Uniform(l, 2) < f.burst_drop)) {
    d.drop = true;
    ++counts_.dropped;
    return d;
  }
  if (Uniform(l, 3) < f.corrupt) {
    d.corrupt = true;
    ++counts_.corrupted;
  }
  if (Uniform(l, 4) < f.duplicate) {
    d.duplicate = true;
    ++counts_.duplicated;
  }
  if (Uniform(l, 5) < f.reorder) {
    d.reorder = true;
    ++counts_.reordered;
  } else if (Uniform(l, 6) < f.delay) {
    d.delay = f.delay_fixed + f.delay_jitter * Uniform(l, 7);
    ++counts_.delayed;
  }
  return d;
}

void FaultInjector::Corrupt(int link, std::uint8_t* data, std::size_t size) {
  const Link& l = links_[static_cast<std::size_t>(link)];
  for (int b = 0; b < l.faults.corrupt_bytes; ++b) {
    const std::uint64_t h = Mix64(l.key ^ Mix64(l.n * 16 + 8) ^ static_cast<std::uint64_t>(b));
    const std::size_t at = static_cast<std::size_t>(h % size);
    const auto flip = static_cast<std::uint8_t>(1 + (h >> 32) % 255);  // never 0
    data[at] = static_cast<std::uint8_t>(data[at] ^ flip);
  }
}

}  // namespace cdi::faults
