#include "cdi/common/input_file.h"

#include <sys/stat.h>

namespace cdi::common {
namespace {

std::string KindOf(mode_t mode) {
  if (S_ISREG(mode)) return "a regular file";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a file";
}

}  // namespace

void RequireRegularFile(const std::string& path, const std::string& what) {
  // stat(2), not open(2): it never blocks and never touches a device.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return;
  throw InputFileError(path + ": not a regular file (" + KindOf(st.st_mode) + "): expected a regular file (" + what +
                       ")");
}

}  // namespace cdi::common
