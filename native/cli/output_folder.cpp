#include "cli/output_folder.h"

#include <filesystem>

namespace a2b::cli {

namespace fs = std::filesystem;

OutputFolder::OutputFolder(std::string path) : path_(std::move(path)) {
  std::error_code ec;
  existed_ = fs::is_directory(path_, ec);
  if (!existed_) return;
  for (fs::directory_iterator it(path_, ec), end; !ec && it != end; it.increment(ec))
    before_.insert(it->path().filename().string());
}

OutputFolder::~OutputFolder() {
  if (kept_) return;
  std::error_code ec;
  if (!existed_) {
    // Made by this command (if it got that far): nothing in it is the user's.
    if (fs::is_directory(path_, ec)) fs::remove_all(path_, ec);
    return;
  }
  std::set<std::string> added;
  for (fs::directory_iterator it(path_, ec), end; !ec && it != end; it.increment(ec))
    if (!before_.count(it->path().filename().string())) added.insert(it->path().string());
  for (const std::string& p : added) fs::remove_all(p, ec);
}

}  // namespace a2b::cli
