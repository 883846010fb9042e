// The a2b command-line program: parses options, calls the core, reports
// errors in one sentence with a non-zero exit. No computation lives here;
// each command is a file of its own in this folder (see command.h).
#include <malloc.h>
#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/command.h"
#include "common/error.h"
#include "common/version.h"

namespace a2b::cli {

namespace {
std::vector<const Command*>& registry() {
  static std::vector<const Command*> table;
  return table;
}
}  // namespace

Command::Command(const char* name_, const char* synopsis_, const char* summary_, CommandFunction run_)
    : name(name_), synopsis(synopsis_), summary(summary_), run(run_) {
  registry().push_back(this);
}

const std::vector<const Command*>& commands() { return registry(); }

namespace {

void print_usage(std::FILE* out) {
  std::vector<const Command*> sorted = commands();
  std::sort(sorted.begin(), sorted.end(), [](auto* a, auto* b) { return std::string(a->name) < b->name; });
  std::fprintf(out, "usage: a2b <command> [options]\n\ncommands:\n");
  for (const Command* c : sorted) std::fprintf(out, "  %s %s\n      %s\n", c->name, c->synopsis, c->summary);
  std::fprintf(out, "  --version\n      print the version\n");
}

// `a2b COMMAND --help` (or -h) anywhere before "--": the command's usage, for
// every command alike, before it parses (and refuses) anything else.
bool asks_for_help(const std::vector<std::string>& args) {
  for (const std::string& a : args) {
    if (a == "--") return false;
    if (a == "--help" || a == "-h") return true;
  }
  return false;
}

int run(int argc, char** argv) {
  std::vector<std::string> rest(argv + 1, argv + argc);
  if (rest.empty() || rest[0] == "-h" || rest[0] == "--help" || rest[0] == "help") {
    print_usage(rest.empty() ? stderr : stdout);
    return rest.empty() ? 2 : 0;
  }
  const std::string name = rest[0];
  rest.erase(rest.begin());
  if (name == "--version" || name == "version") {
    std::printf("a2b %s\n", A2B_VERSION);
    return 0;
  }
  for (const Command* c : commands()) {
    if (name != c->name) continue;
    if (asks_for_help(rest)) {
      std::printf("usage: a2b %s %s\n\n%s\n", c->name, c->synopsis, c->summary);
      return 0;
    }
    return c->run(rest);
  }
  throw InvalidInput("unknown command '" + name + "' (a2b --help lists them)");
}

}  // namespace

// One a2b command runs its stages one after another, each freeing what the
// next no longer needs. Served from the heap and kept there, a stage's freed
// pages are reused by the next one; glibc's default would hand each large
// buffer back to the kernel with munmap and fault fresh zeroed pages in for
// the next, which on a virtual machine costs a host fault per 4 KB page (the
// 10-minute bake touched 250 MB that way, 20 % of its time).
void keep_freed_memory() {
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

Failure current_failure() {
  try {
    throw;
  } catch (const Error& e) {
    return {std::string("a2b: error: ") + e.what()};
  } catch (const std::filesystem::filesystem_error& e) {  // a path the checks before work did not foresee
    return {std::string("a2b: error: ") + e.path1().string() + ": " + e.code().message()};
  } catch (const std::bad_alloc&) {
    return {"a2b: error: out of memory"};
  } catch (const std::exception& e) {
    return {std::string("a2b: internal error: ") + e.what(), 3};
  }
}

}  // namespace a2b::cli

int main(int argc, char** argv) {
  a2b::cli::keep_freed_memory();
  // A write to a closed pipe (ffmpeg gone, `a2b info | head -0`) fails with
  // EPIPE and becomes a sentence, instead of killing a2b with no message.
  signal(SIGPIPE, SIG_IGN);
  try {
    return a2b::cli::run(argc, argv);
  } catch (...) {
    const a2b::cli::Failure failure = a2b::cli::current_failure();
    std::fprintf(stderr, "%s\n", failure.sentence.c_str());
    return failure.status;
  }
}
