// The atomic writer under injected and real I/O errors: every failure
// leaves the previous target intact, removes its temporary file and names
// the path and the system's reason.
#include "cdi/common/atomic_file.h"

#include <dirent.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

namespace cdi::common {
namespace {

std::string Read(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

void Put(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// Names in `dir` other than "." and "..".
int Entries(const std::string& dir) {
  DIR* d = opendir(dir.c_str());
  int n = 0;
  for (dirent* e = readdir(d); e != nullptr; e = readdir(d)) {
    if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0) ++n;
  }
  closedir(d);
  return n;
}

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/cdi-atomic-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    target_ = dir_ + "/out.yaml";
  }
  void TearDown() override { ASSERT_EQ(std::system(("rm -rf " + dir_).c_str()), 0); }
  std::string dir_, target_;
};

TEST_F(AtomicFileTest, WritesAndReplaces) {
  EXPECT_FALSE(WriteFileAtomically(target_, "first\n"));
  EXPECT_EQ(Read(target_), "first\n");
  testing::internal::CaptureStderr();
  EXPECT_TRUE(WriteFileAtomically(target_, "second\n", "cdi-test"));
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "cdi-test: replacing " + target_ + "\n");
  EXPECT_EQ(Read(target_), "second\n");
  EXPECT_EQ(Entries(dir_), 1);  // no temporary file left
}

TEST_F(AtomicFileTest, AReplacementKeepsTheTargetsModeAndAHardLinkTheOldContent) {
  auto mode = [](const std::string& path) {
    struct stat st {};
    EXPECT_EQ(::stat(path.c_str(), &st), 0) << path;
    return st.st_mode & 07777;
  };
  const mode_t mask = ::umask(022);
  ::umask(mask);
  EXPECT_FALSE(WriteFileAtomically(target_, "first\n"));
  EXPECT_EQ(mode(target_), 0666 & ~mask);  // a new file: as open(2) with 0666 makes it
  const std::string link = dir_ + "/link.yaml";
  ASSERT_EQ(::link(target_.c_str(), link.c_str()), 0);
  for (const mode_t m : {mode_t{0600}, mode_t{0640}, mode_t{0664}}) {
    ASSERT_EQ(::chmod(target_.c_str(), m), 0);
    WriteFileAtomically(target_, "next\n");
    EXPECT_EQ(mode(target_), m);
  }
  EXPECT_EQ(Read(link), "first\n");  // the rename gave the path a new file
  // A file written elsewhere (liblcm's log writer) gets the target's mode at its commit.
  ASSERT_EQ(::chmod(target_.c_str(), 0600), 0);
  const std::string temp = TemporaryPathBeside(target_);
  std::ofstream(temp) << "from elsewhere\n";
  ASSERT_EQ(::chmod(temp.c_str(), 0644), 0);
  EXPECT_TRUE(CommitTemporary(temp, target_));
  EXPECT_EQ(mode(target_), 0600);
  EXPECT_EQ(Read(target_), "from elsewhere\n");
}

TEST_F(AtomicFileTest, LargeWritesCrossTheBuffer) {
  std::string big(300000, 'x');
  for (std::size_t i = 0; i < big.size(); i += 997) big[i] = static_cast<char>('a' + i % 26);
  AtomicFile f(target_);
  for (std::size_t i = 0; i < big.size(); i += 1000) f.Write(big.substr(i, 1000));
  EXPECT_EQ(f.size(), big.size());
  f.Commit();
  EXPECT_EQ(Read(target_), big);
}

TEST_F(AtomicFileTest, AbandonedWriteLeavesNothing) {
  Put(target_, "old");
  {
    AtomicFile f(target_);
    f.Write("new");
  }  // destroyed without Commit (an exception elsewhere)
  EXPECT_EQ(Read(target_), "old");
  EXPECT_EQ(Entries(dir_), 1);
}

// One injected failure per system call the writer makes.
struct Injected {
  const char* step;
  int error;
};
int g_error = 0;
const char* g_step = "";
bool Is(const char* s) { return std::strcmp(g_step, s) == 0; }
bool IsDirectory(int fd) {
  struct stat st {};
  return ::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode);
}

const FileIo kFaulty{
    [](const char* p, int fl, mode_t m) { return Is("create") ? (errno = g_error, -1) : ::open(p, fl, m); },
    [](int fd, const void* d, std::size_t n) -> ssize_t {
      return Is("write") ? (errno = g_error, -1) : ::write(fd, d, n);
    },
    [](int fd) {  // "fsync": the file's; "dirsync": its directory's, after the rename
      return (IsDirectory(fd) ? Is("dirsync") : Is("fsync")) ? (errno = g_error, -1) : ::fsync(fd);
    },
    [](int fd) {
      ::close(fd);  // the descriptor is gone either way (POSIX close semantics on Linux)
      return Is("close") ? (errno = g_error, -1) : 0;
    },
    [](const char* a, const char* b) { return Is("rename") ? (errno = g_error, -1) : ::rename(a, b); },
};

TEST_F(AtomicFileTest, EveryInjectedErrorLeavesTheTargetIntact) {
  const Injected cases[] = {{"create", EACCES}, {"create", ENOSPC}, {"create", EIO},   {"write", ENOSPC},
                            {"write", EIO},     {"write", EACCES},  {"fsync", EIO},    {"fsync", ENOSPC},
                            {"close", EIO},     {"close", ENOSPC},  {"close", EACCES}, {"rename", EACCES},
                            {"rename", EIO},    {"rename", ENOSPC}};
  for (const Injected& c : cases) {
    SCOPED_TRACE(std::string(c.step) + " " + std::strerror(c.error));
    Put(target_, "previous content\n");
    g_step = c.step;
    g_error = c.error;
    try {
      AtomicFile f(target_, "cdi-test", kFaulty);
      f.Write(std::string(100000, 'n'));
      f.Commit();
      ADD_FAILURE() << "no error";
    } catch (const FileError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(target_), std::string::npos) << what;
      EXPECT_NE(what.find(std::strerror(c.error)), std::string::npos) << what;
      EXPECT_NE(what.find("untouched"), std::string::npos) << what;
    }
    EXPECT_EQ(Read(target_), "previous content\n");
    EXPECT_EQ(Entries(dir_), 1);
  }
  g_step = "";
}

// The directory's fsync comes after the rename: a failure there cannot keep
// the previous content (the rename has replaced it), so it is reported as
// what it is: the new file is in place and whole, its rename perhaps not yet
// durable. The tool still fails (non-zero exit), and no temporary file is left.
TEST_F(AtomicFileTest, FailedDirectoryFsyncIsReportedAfterTheRename) {
  for (const int error : {EIO, ENOSPC}) {
    SCOPED_TRACE(std::strerror(error));
    Put(target_, "previous content\n");
    g_step = "dirsync";
    g_error = error;
    try {
      AtomicFile f(target_, "", kFaulty);
      f.Write("new content\n");
      f.Commit();
      ADD_FAILURE() << "no error";
    } catch (const FileError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(target_), std::string::npos) << what;
      EXPECT_NE(what.find("fsync of the directory " + dir_), std::string::npos) << what;
      EXPECT_NE(what.find(std::strerror(error)), std::string::npos) << what;
      EXPECT_NE(what.find("holds the new content"), std::string::npos) << what;
    }
    EXPECT_EQ(Read(target_), "new content\n");
    EXPECT_EQ(Entries(dir_), 1);
    const std::string temp = TemporaryPathBeside(target_);
    Put(temp, "written by another library");
    EXPECT_THROW(CommitTemporary(temp, target_, "", kFaulty), FileError);
    EXPECT_EQ(Read(target_), "written by another library");
    EXPECT_EQ(Entries(dir_), 1);
  }
  g_step = "";
  // A file system that cannot fsync a directory (EINVAL) is no failure.
  g_step = "dirsync";
  g_error = EINVAL;
  {
    AtomicFile f(target_, "", kFaulty);
    f.Write("third\n");
    EXPECT_NO_THROW(f.Commit());
  }
  g_step = "";
  EXPECT_EQ(Read(target_), "third\n");
}

TEST_F(AtomicFileTest, CommitTemporaryChecksEveryStep) {
  for (const Injected c : {Injected{"create", EIO}, Injected{"create", EACCES}, Injected{"fsync", EIO},
                           Injected{"close", EIO}, Injected{"rename", EIO}, Injected{"rename", ENOSPC}}) {
    SCOPED_TRACE(std::string(c.step) + " " + std::strerror(c.error));
    Put(target_, "previous");
    const std::string temp = TemporaryPathBeside(target_);
    Put(temp, "written by another library");
    g_step = c.step;
    g_error = c.error;
    EXPECT_THROW(CommitTemporary(temp, target_, "", kFaulty), FileError);
    EXPECT_EQ(Read(target_), "previous");
    EXPECT_EQ(Entries(dir_), 1);
  }
  g_step = "";
  const std::string temp = TemporaryPathBeside(target_);
  Put(temp, "whole");
  EXPECT_TRUE(CommitTemporary(temp, target_));
  EXPECT_EQ(Read(target_), "whole");
}

TEST_F(AtomicFileTest, RealEnospcFromDevFull) {
  // The kernel's own ENOSPC: every write to /dev/full fails with it.
  Put(target_, "previous");
  const FileIo full{[](const char*, int, mode_t) { return ::open("/dev/full", O_WRONLY | O_CLOEXEC); },
                    SystemFileIo().write, SystemFileIo().fsync, SystemFileIo().close, SystemFileIo().rename};
  AtomicFile f(target_, "", full);
  f.Write("some bytes");
  try {
    f.Commit();
    ADD_FAILURE() << "no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(std::strerror(ENOSPC)), std::string::npos) << e.what();
  }
  EXPECT_EQ(Read(target_), "previous");
}

TEST_F(AtomicFileTest, RefusesADeviceOrDirectoryAsTarget) {
  EXPECT_THROW(WriteFileAtomically("/dev/full", "x"), FileError);
  EXPECT_THROW(WriteFileAtomically(dir_, "x"), FileError);
  EXPECT_THROW(WriteFileAtomically("/proc/x", "x"), FileError);
  struct stat st {};
  ASSERT_EQ(stat("/dev/full", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

TEST_F(AtomicFileTest, SameFileSeesThroughSpellingsAndLinks) {
  Put(target_, "x");
  EXPECT_TRUE(SameFile(target_, dir_ + "/./out.yaml"));
  EXPECT_TRUE(SameFile(target_, dir_ + "/../" + dir_.substr(5) + "/out.yaml"));
  ASSERT_EQ(link(target_.c_str(), (dir_ + "/hard").c_str()), 0);
  EXPECT_TRUE(SameFile(target_, dir_ + "/hard"));
  EXPECT_THROW(RefuseSameFile(dir_ + "/hard", target_), FileError);
  Put(dir_ + "/other", "x");
  EXPECT_FALSE(SameFile(target_, dir_ + "/other"));
  EXPECT_FALSE(SameFile(target_, dir_ + "/absent"));
  EXPECT_NO_THROW(RefuseSameFile(dir_ + "/absent", target_));
}

// Runs `body` in a child process; returns its exit status (77 = skipped).
int InChild(const std::function<int()>& body) {
  const pid_t pid = fork();
  if (pid == 0) _exit(body());
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 100;
}

TEST_F(AtomicFileTest, RealEnospcOnASmallTmpfs) {
  // A 64 KiB tmpfs in a private mount namespace (needs root, as the CI runs).
  const std::string mnt = dir_ + "/small";
  ASSERT_EQ(mkdir(mnt.c_str(), 0755), 0);
  const int rc = InChild([&] {
    if (unshare(CLONE_NEWNS) != 0) return 77;
    if (mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) return 77;
    if (mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=64k") != 0) return 77;
    const std::string t = mnt + "/th.yaml";
    Put(t, "previous");
    if (Read(t) != "previous") return 10;
    try {
      WriteFileAtomically(t, std::string(1 << 20, 'x'));
      return 11;  // no error
    } catch (const FileError& e) {
      if (std::string(e.what()).find(std::strerror(ENOSPC)) == std::string::npos) return 12;
    }
    if (Read(t) != "previous") return 13;
    return Entries(mnt) == 1 ? 0 : 14;
  });
  if (rc == 77) GTEST_SKIP() << "no mount namespace (not root)";
  EXPECT_EQ(rc, 0);
}

TEST_F(AtomicFileTest, RealEaccesAtCreate) {
  // As an unprivileged user in a directory it may not write (root bypasses modes).
  Put(target_, "previous");
  ASSERT_EQ(chmod(dir_.c_str(), 0755), 0);
  const int rc = InChild([&] {
    if (getuid() == 0 && setuid(65534) != 0) return 77;
    try {
      WriteFileAtomically(target_, "new");
      return 11;
    } catch (const FileError& e) {
      return std::string(e.what()).find(std::strerror(EACCES)) != std::string::npos ? 0 : 12;
    }
  });
  if (rc == 77) GTEST_SKIP() << "cannot drop privileges";
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(Read(target_), "previous");
}

}  // namespace
}  // namespace cdi::common
