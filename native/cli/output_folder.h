// A folder a command writes its outputs into, made whole or not at all: if the
// command fails (an exception leaves its scope before keep()), what it added
// to the folder is removed again, and the folder too when the command made it.
// Files that were there before are left alone. (A file the command replaced
// in the folder went through a temporary + rename, so it is either the old
// one or the new one, never partial.)
#pragma once

#include <set>
#include <string>
#include <vector>

namespace a2b::cli {

class OutputFolder {
 public:
  explicit OutputFolder(std::string path);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  void keep() { kept_ = true; }

 private:
  std::string path_;
  std::string made_;  // the outermost folder of path_ that did not exist (create_directories makes it too)
  bool existed_ = false, kept_ = false;
  std::set<std::string> before_;  // the names in the folder when the command started
};

// The same for files a command writes one after another (a bake's keypoint
// stream, then its GLB): if the command fails before keep(), each that did not
// exist when it started is removed (empty paths are skipped).
class OutputFiles {
 public:
  explicit OutputFiles(const std::vector<std::string>& paths);
  ~OutputFiles();
  OutputFiles(const OutputFiles&) = delete;
  OutputFiles& operator=(const OutputFiles&) = delete;

  void keep() { kept_ = true; }

 private:
  std::vector<std::string> new_;  // the paths that did not exist
  bool kept_ = false;
};

}  // namespace a2b::cli
