#include "common/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "common/error.h"

namespace a2b {
namespace fs = std::filesystem;

namespace {
std::atomic<unsigned> temp_counter{0};

// ".<name>.tmp-": the start of every temporary name for `name`. A file name
// may have 255 bytes, and the temporary's "." + ".tmp-<pid>-<n>" adds up to
// 24 more, so a long name is cut to leave room: a valid 250-byte output name
// gets a valid temporary.
std::string temp_prefix(const std::string& name) {
  constexpr size_t kNameMax = 255, kAdded = 1 + 5 + 7 + 1 + 10;  // ".", ".tmp-", pid, "-", counter
  return "." + name.substr(0, std::min(name.size(), kNameMax - kAdded)) + ".tmp-";
}
}  // namespace

AtomicFile::AtomicFile(std::string final_path) : final_path_(std::move(final_path)) {
  if (final_path_.empty()) throw InvalidInput("output path is empty");
  fs::path dest(final_path_);
  fs::path dir = dest.parent_path().empty() ? fs::path(".") : dest.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InvalidInput(final_path_ + ": folder '" + dir.string() + "' does not exist");
  if (fs::is_directory(dest, ec))
    throw InvalidInput(final_path_ + ": is a folder, expected a file name");
  temp_path_ = (dir / (temp_prefix(dest.filename().string()) + std::to_string(getpid()) + "-" +
                       std::to_string(temp_counter++)))
                   .string();
  file_ = std::fopen(temp_path_.c_str(), "wb");
  if (!file_)
    throw InvalidInput(final_path_ + ": cannot write in '" + dir.string() + "' (" +
                       std::strerror(errno) + ")");
}

AtomicFile::~AtomicFile() {
  if (file_) std::fclose(file_);
  if (!committed_) std::remove(temp_path_.c_str());
}

void AtomicFile::write(const void* data, size_t bytes) {
  if (bytes && std::fwrite(data, 1, bytes, file_) != bytes)
    throw Error(final_path_ + ": write failed (" + std::strerror(errno) + ")");
}

void AtomicFile::commit() {
  if (std::fflush(file_) != 0 || fsync(fileno(file_)) != 0)
    throw Error(final_path_ + ": write failed (" + std::strerror(errno) + ")");
  std::fclose(file_);
  file_ = nullptr;
  if (std::rename(temp_path_.c_str(), final_path_.c_str()) != 0)
    throw Error(final_path_ + ": cannot rename the finished output into place (" +
                std::strerror(errno) + ")");
  committed_ = true;
}

void check_output_path(const std::string& final_path) {
  AtomicFile probe(final_path);  // opens the temporary; dropped uncommitted, it is removed
}

int remove_stale_temp_files(const std::string& final_path) {
  const fs::path dest(final_path);
  const fs::path dir = dest.parent_path().empty() ? fs::path(".") : dest.parent_path();
  const std::string prefix = temp_prefix(dest.filename().string());
  std::error_code ec;
  int removed = 0;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    // "<pid>-<n>" after the prefix.
    const std::string rest = name.substr(prefix.size());
    const size_t dash = rest.find('-');
    if (dash == 0 || dash == std::string::npos || rest.find_first_not_of("0123456789-") != std::string::npos) continue;
    const long pid = std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
    if (pid <= 0 || (kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)) {
      std::error_code rm;
      if (fs::remove(it->path(), rm)) ++removed;
    }
  }
  return removed;
}

}  // namespace a2b
