#include "cli/output_folder.h"

#include <filesystem>

namespace a2b::cli {

namespace fs = std::filesystem;

OutputFolder::OutputFolder(std::string path) : path_(std::move(path)) {
  std::error_code ec;
  existed_ = fs::is_directory(path_, ec);
  if (!existed_) {
    fs::path p = fs::absolute(path_, ec).lexically_normal();
    if (p.filename().empty()) p = p.parent_path();  // "out/"
    while (p.has_parent_path() && p.parent_path() != p && !fs::exists(fs::symlink_status(p.parent_path(), ec)))
      p = p.parent_path();
    made_ = p.string();
    return;
  }
  for (fs::directory_iterator it(path_, ec), end; !ec && it != end; it.increment(ec))
    before_.insert(it->path().filename().string());
}

OutputFolder::~OutputFolder() {
  if (kept_) return;
  std::error_code ec;
  if (!existed_) {
    // Made by this command (if it got that far), with any folders above it
    // that did not exist: nothing in them is the user's.
    if (!made_.empty() && fs::is_directory(fs::symlink_status(made_, ec))) fs::remove_all(made_, ec);
    return;
  }
  std::set<std::string> added;
  for (fs::directory_iterator it(path_, ec), end; !ec && it != end; it.increment(ec))
    if (!before_.count(it->path().filename().string())) added.insert(it->path().string());
  for (const std::string& p : added) fs::remove_all(p, ec);
}

OutputFiles::OutputFiles(const std::vector<std::string>& paths) {
  std::error_code ec;
  for (const std::string& p : paths)
    if (!p.empty() && !fs::exists(fs::symlink_status(p, ec))) new_.push_back(p);
}

OutputFiles::~OutputFiles() {
  if (kept_) return;
  std::error_code ec;
  for (const std::string& p : new_)
    if (fs::is_regular_file(fs::symlink_status(p, ec))) fs::remove(p, ec);
}

}  // namespace a2b::cli
