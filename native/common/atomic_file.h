// Outputs are written to a temporary name beside the destination and renamed
// over it only when complete, so a failure or a kill never leaves a partial
// file under the final name and never damages the previous one (DESIGN.md,
// "Errors").
#pragma once

#include <cstdio>
#include <string>

namespace a2b {

class AtomicFile {
 public:
  // Opens "<dir>/.<name>.tmp-<pid>-<n>" for writing. Throws InvalidInput when
  // the destination's folder does not exist or cannot be written.
  explicit AtomicFile(std::string final_path);
  ~AtomicFile();  // removes the temporary file unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, size_t bytes);
  void write(const std::string& text) { write(text.data(), text.size()); }
  // Flushes, fsyncs and renames the temporary file to the final path.
  void commit();

  const std::string& path() const { return final_path_; }

 private:
  std::string final_path_;
  std::string temp_path_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

// Throws what AtomicFile(final_path) would (a missing folder, a folder in
// the way, a place that cannot be written), without leaving a file: for
// commands that must refuse a bad output before hours of work.
void check_output_path(const std::string& final_path);

// Removes the temporary files that killed runs left for `final_path`
// (".<name>.tmp-<pid>-<n>" whose process no longer exists); a live writer's
// file is left alone. Commands call it for their main outputs before writing,
// so that a kill leaves at most one stale temporary per output, until the
// next run. Returns how many were removed.
int remove_stale_temp_files(const std::string& final_path);

}  // namespace a2b
