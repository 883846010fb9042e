#include "common/atomic_folder.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>

#include "common/error.h"

namespace a2b {
namespace fs = std::filesystem;

namespace {
std::atomic<unsigned> folder_counter{0};

std::string sibling(const fs::path& dest, const char* tag) {
  const fs::path dir = dest.parent_path().empty() ? fs::path(".") : dest.parent_path();
  return (dir / ("." + dest.filename().string() + tag + std::to_string(getpid()) + "-" +
                 std::to_string(folder_counter++)))
      .string();
}
}  // namespace

AtomicFolder::AtomicFolder(std::string final_path, const std::string& replaceable_suffix)
    : final_path_(std::move(final_path)) {
  fs::path dest = fs::path(final_path_).lexically_normal();
  if (dest.filename().empty()) dest = dest.parent_path();  // "out/" names the folder "out"
  if (dest.empty() || dest == "." || dest == ".." || dest == dest.root_path())
    throw InvalidInput(final_path_ + ": cannot be replaced as a whole; name a new or empty folder");
  final_path_ = dest.string();
  std::error_code ec;
  const fs::path parent = dest.parent_path().empty() ? fs::path(".") : dest.parent_path();
  if (!fs::is_directory(parent, ec)) throw InvalidInput(final_path_ + ": folder '" + parent.string() + "' does not exist");
  if (fs::exists(fs::symlink_status(dest, ec))) {
    if (!fs::is_directory(fs::symlink_status(dest, ec)))
      throw InvalidInput(final_path_ + ": is a file (or a link), expected a folder");
    for (fs::directory_iterator it(dest, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      const bool ours = it->is_regular_file(ec) && name.size() > replaceable_suffix.size() &&
                        name.compare(name.size() - replaceable_suffix.size(), std::string::npos, replaceable_suffix) == 0;
      if (!ours)
        throw InvalidInput(final_path_ + ": holds '" + name + "', which a2b did not write; the folder is replaced " +
                           "whole, so give a new or empty one");
    }
  }
  temp_path_ = sibling(dest, ".tmp-");
  if (!fs::create_directory(temp_path_, ec))
    throw InvalidInput(final_path_ + ": cannot write in '" + parent.string() + "' (" + ec.message() + ")");
}

AtomicFolder::~AtomicFolder() {
  std::error_code ec;
  if (!committed_) fs::remove_all(temp_path_, ec);
}

void AtomicFolder::commit() {
  std::error_code ec;
  std::string old;
  if (fs::exists(final_path_, ec)) {
    old = sibling(fs::path(final_path_), ".old-");
    fs::rename(final_path_, old, ec);
    if (ec) throw Error(final_path_ + ": cannot move the earlier folder aside (" + ec.message() + ")");
  }
  fs::rename(temp_path_, final_path_, ec);
  if (ec) {
    std::error_code back;
    if (!old.empty()) fs::rename(old, final_path_, back);
    throw Error(final_path_ + ": cannot rename the finished folder into place (" + ec.message() + ")");
  }
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace a2b
