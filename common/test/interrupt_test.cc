// SIGINT and SIGTERM before a loop takes over (cdi/common/interrupt.h): the
// handler removes the registered temporary files, says so and exits 130.
#include "cdi/common/interrupt.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "cdi/common/atomic_file.h"

namespace cdi::common {
namespace {

std::string PrivateFile(const std::string& name) {
  static const std::string dir = [] {
    std::string t = ::testing::TempDir() + "cdi-interrupt-test-XXXXXX";
    if (::mkdtemp(t.data()) == nullptr) std::abort();
    return t + "/";
  }();
  return dir + name;
}

bool Exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

TEST(Interrupt, ASignalRemovesTheRegisteredTemporariesAndExits130) {
  const std::string registered = PrivateFile("registered.tmp"), released = PrivateFile("released.tmp");
  const std::string other = PrivateFile("other");
  for (const int signo : {SIGTERM, SIGINT}) {
    for (const std::string& p : {registered, released, other}) std::ofstream(p) << "x";
    EXPECT_EXIT(
        {
          InstallInterruptHandler("cdi-test");
          TemporaryRegistration r(registered);
          TemporaryRegistration gone(released);
          gone.Release();
          std::raise(signo);
        },
        ::testing::ExitedWithCode(130), std::string("cdi-test: interrupted by ") + SignalName(signo));
    EXPECT_FALSE(Exists(registered));
    EXPECT_TRUE(Exists(released));  // released: not the handler's to remove
    EXPECT_TRUE(Exists(other));
  }
}

TEST(Interrupt, AnAtomicFilesTemporaryIsRemovedAndTheTargetUntouched) {
  const std::string target = PrivateFile("out.txt");
  std::ofstream(target) << "before";
  EXPECT_EXIT(
      {
        InstallInterruptHandler("cdi-test");
        AtomicFile f(target);
        f.Write("partial");
        std::raise(SIGTERM);
      },
      ::testing::ExitedWithCode(130), "cdi-test: interrupted by SIGTERM");
  std::ifstream in(target);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "before");
  for (const auto& e : std::filesystem::directory_iterator(target.substr(0, target.rfind('/')))) {
    EXPECT_EQ(e.path().filename().string().rfind(".out.txt.tmp-", 0), std::string::npos) << e.path();
  }
}

TEST(Interrupt, InALoopASignalIsOnlyRecorded) {
  EXPECT_EXIT(
      {
        InstallInterruptHandler("cdi-test");
        SetGracefulStop(true);
        std::raise(SIGINT);
        std::exit(InterruptSignal() == SIGINT ? 7 : 8);
      },
      ::testing::ExitedWithCode(7), "");
}

}  // namespace
}  // namespace cdi::common
