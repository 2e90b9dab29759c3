// Every input reader's regular-file check: a FIFO, a device and a directory
// are refused by type without being opened; a regular file and a missing path
// pass (the caller's open reports the missing one).
#include "cdi/common/input_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <string>

namespace cdi::common {
namespace {

std::string Refusal(const std::string& path) {
  try {
    RequireRegularFile(path, "a CSV recording");
  } catch (const InputFileError& e) {
    return e.what();
  }
  return "";
}

TEST(RequireRegularFile, RefusesAFifoADeviceAndADirectoryByType) {
  const std::string fifo = testing::TempDir() + "input_fifo.csv";
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // No writer ever opens it: an open(2) here would block for ever.
  EXPECT_EQ(Refusal(fifo), fifo + ": not a regular file (a FIFO): expected a regular file (a CSV recording)");
  ::unlink(fifo.c_str());
  EXPECT_EQ(Refusal("/dev/zero"),
            "/dev/zero: not a regular file (a character device): expected a regular file (a CSV recording)");
  EXPECT_EQ(Refusal("/"), "/: not a regular file (a directory): expected a regular file (a CSV recording)");
}

TEST(RequireRegularFile, PassesARegularFileAndAMissingPath) {
  const std::string file = testing::TempDir() + "input_regular.csv";
  std::ofstream(file) << "t [s]\n";
  EXPECT_EQ(Refusal(file), "");
  const std::string link = testing::TempDir() + "input_link.csv";
  ::unlink(link.c_str());
  ASSERT_EQ(::symlink(file.c_str(), link.c_str()), 0);
  EXPECT_EQ(Refusal(link), "") << "a symbolic link to a regular file is that file";
  ::unlink(link.c_str());
  EXPECT_EQ(Refusal("/nonexistent/cdi.csv"), "");
}

}  // namespace
}  // namespace cdi::common
