// A folder output replaced whole (issue 17): the files are written into a
// temporary folder beside the destination, which takes the old folder's place
// only when complete, so that a shorter run never leaves a longer run's extra
// files behind and a failure leaves the old folder as it was.
#pragma once

#include <string>

namespace a2b {

class AtomicFolder {
 public:
  // Makes "<parent>/.<name>.tmp-<pid>-<n>". An existing destination may hold
  // only files whose names end in `replaceable_suffix` (what an earlier run
  // wrote); anything else is refused in a sentence, so that pointing the
  // output at a folder of other files cannot delete them.
  AtomicFolder(std::string final_path, const std::string& replaceable_suffix);
  ~AtomicFolder();  // removes the temporary folder unless commit() succeeded
  AtomicFolder(const AtomicFolder&) = delete;
  AtomicFolder& operator=(const AtomicFolder&) = delete;

  const std::string& temp_path() const { return temp_path_; }  // where the files go
  void commit();  // the old folder (if any) out of the way, the new one in, the old removed

 private:
  std::string final_path_, temp_path_;
  bool committed_ = false;
};

}  // namespace a2b
