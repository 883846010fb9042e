#include "common/open_error.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>

namespace a2b {

std::string open_error(int err) {
  switch (err) {
    case ENOENT:
    case ENOTDIR:
      return "no such file";
    case ELOOP:
      return "a symlink loop, a link that leads back to itself";
    case EACCES:
      return "permission denied";
    default:
      return std::strerror(err);
  }
}

std::string not_a_file(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode) || S_ISDIR(st.st_mode)) return "";
  if (S_ISFIFO(st.st_mode) || S_ISSOCK(st.st_mode))
    return "is a pipe, not a file; a2b reads files (save the stream to a file first)";
  return "is a device, not a file";
}

}  // namespace a2b
