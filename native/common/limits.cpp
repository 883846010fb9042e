#include "common/limits.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>

#include "common/open_error.h"

namespace a2b {

bool read_whole_file(const std::string& path, uint64_t max_bytes, const char* what, std::string& out,
                     std::string& why) {
  auto too_large = [&](const std::string& size) {
    why = "is " + size + " bytes; a2b reads " + what + " files of at most " + std::to_string(max_bytes) + " bytes";
    return false;
  };
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    why = std::string("cannot open the ") + what + " file (" + open_error(errno) + ")";
    return false;
  }
  if (const std::string not_file = not_a_file(path); !not_file.empty()) {  // a FIFO would block the open
    why = not_file;
    return false;
  }
  if (S_ISDIR(st.st_mode)) {
    why = std::string("is a folder, expected a ") + what + " file";
    return false;
  }
  // A regular file's size is known before reading: a huge one is never loaded.
  if (S_ISREG(st.st_mode) && static_cast<uint64_t>(st.st_size) > max_bytes) return too_large(std::to_string(st.st_size));
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    why = std::string("cannot open the ") + what + " file (" + open_error(errno) + ")";
    return false;
  }
  // Read in blocks (a pipe has no size) and stop one byte past the limit.
  out.clear();
  char block[1 << 16];
  size_t got = 0;
  while (out.size() <= max_bytes && (got = std::fread(block, 1, sizeof block, f)) > 0) out.append(block, got);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) {
    why = std::string("could not be read (a read error in the ") + what + " file)";
    return false;
  }
  if (out.size() > max_bytes) return too_large("more than " + std::to_string(max_bytes));
  return true;
}

std::string json_limit_breach(const std::string& text, uint64_t max_bytes, const char* what) {
  if (text.size() > max_bytes)
    return std::string("the ") + what + " is " + std::to_string(text.size()) + " bytes of JSON; a2b reads at most " +
           std::to_string(max_bytes);
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;  // the escaped character cannot end the string
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > limits::kMaxJsonDepth)
        return std::string("the ") + what + " nests arrays and objects more than " +
               std::to_string(limits::kMaxJsonDepth) + " levels deep";
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return "";
}

}  // namespace a2b
