// The CLI's command table. Each command lives in its own file and registers
// itself with one static `Command` object, so adding a command touches no
// other file:
//
//   static const a2b::cli::Command features{"features", "IN -o OUT.npy", "MFCC-28 …", &run_features};
#pragma once

#include <string>
#include <vector>

namespace a2b::cli {

using CommandFunction = int (*)(const std::vector<std::string>& args);

struct Command {
  Command(const char* name, const char* synopsis, const char* summary, CommandFunction run);
  const char* name;
  const char* synopsis;
  const char* summary;
  CommandFunction run;
};

const std::vector<const Command*>& commands();

// The exception in flight (call inside a catch) as one sentence for stderr,
// "a2b: error: ..." with exit status 1, or "a2b: internal error: ..." with 3:
// the wording of every failure, whether main() or one bake of a batch meets it.
struct Failure {
  std::string sentence;
  int status = 1;
};
Failure current_failure();

}  // namespace a2b::cli
