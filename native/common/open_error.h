// Why a file could not be opened, in the words of a2b's messages, from errno
// right after the failed stat/open (issue 17: a symlink loop was "no such
// file"): "no such file", "a symlink loop, a link that leads back to
// itself", "permission denied", else the system's text.
#pragma once

#include <string>

namespace a2b {

std::string open_error(int err);

// "" for a regular file, a folder or a path that does not exist (the reader's
// own checks say why); else why a2b does not read it — a pipe or /dev/stdin
// would block or never end, a device has no size: "is a pipe, not a file;
// a2b reads files (save the stream to a file first)", "is a device, not a file".
std::string not_a_file(const std::string& path);

}  // namespace a2b
