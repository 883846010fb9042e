// Why a file could not be opened, in the words of a2b's messages, from errno
// right after the failed stat/open (issue 17: a symlink loop was "no such
// file"): "no such file", "a symlink loop, a link that leads back to
// itself", "permission denied", else the system's text.
#pragma once

#include <string>

namespace a2b {

std::string open_error(int err);

}  // namespace a2b
