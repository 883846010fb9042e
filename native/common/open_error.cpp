#include "common/open_error.h"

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

}  // namespace a2b
