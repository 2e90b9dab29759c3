// The shared command-line rule of the apps (apps/common/app_main.h): every
// numeric option finite and in its range, an unchecked one refused at
// start-up, --check-options.
#include "app_main.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace cdi::apps {
namespace {

using common::ExitCode;
using common::ToInt;

// Parses `args` after a program name; the exit code, or -1 for "run".
int Parse(CLI::App& app, std::vector<std::string> args) {
  std::vector<char*> argv{
      const_cast<char*>("cdi-test")};  // NOLINT(cppcoreguidelines-pro-type-const-cast): CLI11 takes char**
  for (std::string& a : args) argv.push_back(a.data());
  return ParseCommandLine(app, static_cast<int>(argv.size()), argv.data()).value_or(-1);
}

TEST(Within, RefusesWhatIsNotAFiniteNumberInRange) {
  for (const char* v : {"nan", "NaN", "inf", "-inf", "1e308", "-0.1", "3600.5", "1s", " 1"}) {
    double x = 1.0;
    CLI::App app;
    app.add_option("--timeout", x)->check(Within(1e-3, 3600.0, "s"));
    testing::internal::CaptureStderr();
    EXPECT_EQ(Parse(app, {"--timeout", v}), ToInt(ExitCode::kUsage)) << v;
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("--timeout: value '" + std::string(v) + "': expected a finite number in [0.001, 3600] s"),
              std::string::npos)
        << err;
  }
  double x = 1.0;
  CLI::App app;
  app.add_option("--timeout", x)->check(Within(1e-3, 3600.0, "s"));
  EXPECT_EQ(Parse(app, {"--timeout", "0.5"}), -1);
  EXPECT_EQ(x, 0.5);
}

TEST(ZeroOrWithin, TakesZeroAndTheRangeOnly) {
  for (const char* v : {"0", "0.0", "0.01", "50"}) {
    double x = 1.0;
    CLI::App app;
    app.add_option("--speed", x)->check(ZeroOrWithin(1e-2, 50.0, "rad/s"));
    EXPECT_EQ(Parse(app, {"--speed", v}), -1) << v;
  }
  for (const char* v : {"nan", "1e-9", "-1", "51"}) {
    double x = 1.0;
    CLI::App app;
    app.add_option("--speed", x)->check(ZeroOrWithin(1e-2, 50.0, "rad/s"));
    testing::internal::CaptureStderr();
    EXPECT_EQ(Parse(app, {"--speed", v}), ToInt(ExitCode::kUsage)) << v;
    testing::internal::GetCapturedStderr();
  }
}

TEST(IntegerIn, ASeedNeverWraps) {
  for (const char* v : {"-1", "18446744073709551615", "1.5", "1e3", "nan", " 1"}) {
    std::uint64_t seed = 7;
    CLI::App app;
    app.add_option("--seed", seed)->check(IntegerIn(0, kMaxSeed, ""));
    testing::internal::CaptureStderr();
    EXPECT_EQ(Parse(app, {"--seed", v}), ToInt(ExitCode::kUsage)) << v;
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("--seed: value '" + std::string(v) + "': expected an integer in [0, 9223372036854775807]"),
              std::string::npos)
        << err;
    EXPECT_EQ(seed, 7u);
  }
  std::uint64_t seed = 7;
  CLI::App app;
  app.add_option("--seed", seed)->check(IntegerIn(0, kMaxSeed, ""));
  EXPECT_EQ(Parse(app, {"--seed", "9223372036854775807"}), -1);
  EXPECT_EQ(seed, 9223372036854775807u);
}

TEST(ParseCommandLine, RefusesToRunANumericOptionWithoutARange) {
  double x = 1.0;
  int n = 1;
  std::vector<double> list;
  std::string text;
  CLI::App app;
  app.add_option("--x", x);
  app.add_option("--n", n)->check(CLI::Range(0, 10));  // CLI11's own range is no cdi range (NaN passes it)
  app.add_option("--list", list);
  app.add_option("--text", text);
  double y = 1.0;
  app.add_subcommand("run")->add_option("--y", y);
  EXPECT_EQ(UncheckedNumericOptions(app), (std::vector<std::string>{"--x", "--n", "--list", "run --y"}));
  testing::internal::CaptureStderr();
  EXPECT_EQ(Parse(app, {"--help"}), ToInt(ExitCode::kError));
  EXPECT_NE(testing::internal::GetCapturedStderr().find("numeric options without a range"), std::string::npos);
}

TEST(ParseCommandLine, CheckOptionsStopsAfterTheChecks) {
  double x = 1.0;
  bool cross_checked = false;
  CLI::App app;
  app.add_option("--x", x)->check(Within(0.0, 2.0, ""));
  app.callback([&] { cross_checked = true; });
  testing::internal::CaptureStdout();
  EXPECT_EQ(Parse(app, {"--x", "2", "--check-options"}), 0);
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "command line ok\n");
  EXPECT_TRUE(cross_checked);
  CLI::App bad;
  bad.add_option("--x", x)->check(Within(0.0, 2.0, ""));
  testing::internal::CaptureStderr();
  EXPECT_EQ(Parse(bad, {"--x", "nan", "--check-options"}), ToInt(ExitCode::kUsage));
  testing::internal::GetCapturedStderr();
}

}  // namespace
}  // namespace cdi::apps
