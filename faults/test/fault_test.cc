#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "cdi/common/config.h"
#include "cdi/faults/fault_injector.h"
#include "cdi/faults/fault_plan.h"

namespace cdi::faults {

using common::ConfigError;
namespace {

FaultPlan Plan(const std::string& yaml) { return ParseFaultPlan(yaml, "plan.yaml"); }

TEST(FaultPlan, ParsesRulesAndProcessFaults) {
  const FaultPlan p = Plan(R"(
seed: 7
network:
  - channels: ["*"]
    drop: 0.05
    duplicate: 0.01
  - channels: [OBSERVER_STATUS]
    receivers: [reaction]
    burst: {enter: 0.01, exit: 0.5}
    delay: {probability: 0.1, fixed: 0.002, jitter: 0.001}
    corrupt: {probability: 0.02, bytes: 3}
processes:
  - {process: observer, action: restart, at: 3.0}
  - {process: plant, action: stall, at: 2.0, duration: 1.5}
)");
  EXPECT_EQ(p.seed, 7u);
  ASSERT_EQ(p.network.size(), 2u);
  ASSERT_EQ(p.processes.size(), 2u);
  EXPECT_EQ(p.processes[0].action, ProcessFault::Action::kRestart);
  EXPECT_DOUBLE_EQ(p.processes[1].duration, 1.5);
  // The last matching rule wins; a base name matches its suffixed channels.
  EXPECT_DOUBLE_EQ(p.For("reaction", "OBSERVER_STATUS_second_order").burst_enter, 0.01);
  EXPECT_DOUBLE_EQ(p.For("reaction", "OBSERVER_STATUS_second_order").drop, 0.0);
  EXPECT_EQ(p.For("reaction", "OBSERVER_STATUS_second_order").corrupt_bytes, 3);
  EXPECT_DOUBLE_EQ(p.For("observer", "OBSERVER_STATUS_x").drop, 0.05);
  EXPECT_DOUBLE_EQ(p.For("plant", "ARM_COMMAND").drop, 0.05);
  EXPECT_FALSE(p.For("plant", "OBSERVER_STATUSX").burst_enter > 0);
  const std::string json = FaultPlanJson(p);
  EXPECT_NE(json.find("\"action\": \"restart\""), std::string::npos);
}

TEST(FaultPlan, ErrorsNameKeyValueAndExpectation) {
  auto message = [](const std::string& yaml) {
    try {
      ParseFaultPlan(yaml, "plan.yaml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("seed: 1\nnetwork:\n  - {channels: ['*'], drop: 1.5}\n").find("drop"), std::string::npos);
  EXPECT_NE(message("seed: 1\nnetwork:\n  - {channels: ['*'], drop: 1.5}\n").find("plan.yaml"), std::string::npos);
  EXPECT_NE(message("seed: 1\nnetwork:\n  - {channels: ['*'], dorp: 0.1}\n").find("dorp"), std::string::npos);
  EXPECT_NE(message("seed: 1\nprocesses:\n  - {process: logger, action: kill, at: 1}\n").find("logger"),
            std::string::npos);
  EXPECT_NE(message("seed: 1\nprocesses:\n  - {process: plant, action: kill, at: 1, duration: 2}\n").find("duration"),
            std::string::npos);
  EXPECT_NE(message("seed: 1\nprocesses:\n  - {process: plant, action: stall, at: 1}\n").find("duration"),
            std::string::npos);
}

TEST(FaultPlan, ChannelsMustBeCdiChannels) {
  // A typo matched nothing: the plan injected no fault without a word.
  try {
    ParseFaultPlan("seed: 1\nnetwork:\n  - {channels: [ARM_STAT], drop: 0.1}\n", "plan.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("plan.yaml: key 'network[0].channels': value 'ARM_STAT': expected one of {*, ARM_STATE"),
              std::string::npos)
        << what;
  }
  for (const char* c : {"'*'", "ARM_STATE", "ARM_COMMAND", "GROUND_TRUTH", "OBSERVER_STATUS", "COLLISION_EVENT",
                        "REACTION_STATUS", "HEALTH", "OPERATOR", "OBSERVER_STATUS_first_order"}) {
    EXPECT_NO_THROW(ParseFaultPlan(std::string("seed: 1\nnetwork:\n  - {channels: [") + c + "], drop: 0.1}\n", "p"))
        << c;
  }
}

TEST(FaultInjector, SameSeedSameFatesOtherSeedOthers) {
  const std::string yaml = "seed: 3\nnetwork:\n  - {channels: ['*'], drop: 0.2, duplicate: 0.1, reorder: 0.1}\n";
  FaultInjector a(Plan(yaml), "plant"), b(Plan(yaml), "plant"), c(Plan(yaml), "observer");
  const int la = a.AddLink("ARM_COMMAND"), lb = b.AddLink("ARM_COMMAND"), lc = c.AddLink("ARM_COMMAND");
  int same_as_other_process = 0;
  for (int i = 0; i < 1000; ++i) {
    const FaultDecision x = a.Decide(la), y = b.Decide(lb), z = c.Decide(lc);
    ASSERT_EQ(x.drop, y.drop);
    ASSERT_EQ(x.duplicate, y.duplicate);
    ASSERT_EQ(x.reorder, y.reorder);
    same_as_other_process += x.drop == z.drop;
  }
  // Another receiver draws independently: it agrees on drop with probability
  // 0.8² + 0.2² = 0.68, not always.
  EXPECT_LT(same_as_other_process, 760);
}

TEST(FaultInjector, IndependentRatesMatchThePlan) {
  FaultInjector f(Plan("seed: 1\nnetwork:\n  - {channels: ['*'], drop: 0.05, duplicate: 0.01, reorder: 0.01}\n"),
                  "reaction");
  const int l = f.AddLink("ARM_STATE");
  const int n = 200000;
  for (int i = 0; i < n; ++i) f.Decide(l);
  // Binomial: 5 standard deviations. Duplicates and reorders are drawn only
  // for datagrams that were not dropped (0.95 n of them).
  auto within = [&](std::int64_t count, double p, double trials) {
    const double sd = std::sqrt(trials * p * (1 - p));
    EXPECT_NEAR(static_cast<double>(count), trials * p, 5 * sd);
  };
  within(f.counts().dropped, 0.05, n);
  within(f.counts().duplicated, 0.01, 0.95 * n);
  within(f.counts().reordered, 0.01, 0.95 * n);
}

TEST(FaultInjector, GilbertElliottBurstsHaveGeometricLengths) {
  // Stationary loss enter/(enter + exit) = 0.01/0.26; mean burst 1/exit = 4.
  FaultInjector f(Plan("seed: 5\nnetwork:\n  - {channels: ['*'], burst: {enter: 0.01, exit: 0.25}}\n"), "plant");
  const int l = f.AddLink("ARM_COMMAND");
  const int n = 400000;
  int bursts = 0, run = 0;
  long lost = 0;
  for (int i = 0; i < n; ++i) {
    const bool d = f.Decide(l).drop;
    lost += d;
    if (d) ++run;
    if (!d && run > 0) {
      ++bursts;
      run = 0;
    }
  }
  const double mean_burst = static_cast<double>(lost) / bursts;
  // ~1500 bursts: the mean of a geometric(0.25) has sd sqrt(12)/sqrt(1500) ≈ 0.09.
  EXPECT_NEAR(mean_burst, 4.0, 0.5);
  EXPECT_NEAR(static_cast<double>(lost) / n, 0.01 / 0.26, 0.006);
}

TEST(FaultInjector, CorruptChangesBytesAndNoFaultsChangeNothing) {
  FaultInjector f(Plan("seed: 2\nnetwork:\n  - {channels: [ARM_STATE], corrupt: {probability: 1.0, bytes: 1}}\n"),
                  "observer");
  const int state = f.AddLink("ARM_STATE"), command = f.AddLink("ARM_COMMAND");
  EXPECT_FALSE(f.Active(command));
  for (int i = 0; i < 100; ++i) {
    const FaultDecision d = f.Decide(state);
    ASSERT_TRUE(d.corrupt);
    std::vector<std::uint8_t> bytes(37, 0x5a), copy = bytes;
    f.Corrupt(state, bytes.data(), bytes.size());
    int changed = 0;
    for (std::size_t k = 0; k < bytes.size(); ++k) changed += bytes[k] != copy[k];
    ASSERT_EQ(changed, 1);
    const FaultDecision none = f.Decide(command);
    ASSERT_FALSE(none.drop || none.corrupt || none.duplicate || none.reorder || none.delay > 0);
  }
}

}  // namespace
}  // namespace cdi::faults
