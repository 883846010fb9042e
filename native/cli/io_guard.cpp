#include "cli/io_guard.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>

#include <filesystem>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/open_error.h"

namespace a2b::cli {
namespace {

namespace fs = std::filesystem;

// A path as the kernel will reach it: the real path of the longest part that
// exists (symlinks and `..` resolved) + the rest, and the file's identity when
// it exists (hard links to one file are the same file).
struct Resolved {
  std::string given;
  fs::path real;
  bool exists = false, folder = false;
  dev_t device = 0;
  ino_t inode = 0;
};

Resolved resolve(const std::string& path) {
  Resolved r;
  r.given = path;
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  r.real = fs::weakly_canonical(absolute, ec);
  if (ec) r.real = absolute.lexically_normal();  // a symlink loop: compared as written
  struct stat st {};
  if (stat(path.c_str(), &st) == 0) {
    r.exists = true;
    r.folder = S_ISDIR(st.st_mode);
    r.device = st.st_dev;
    r.inode = st.st_ino;
  }
  return r;
}

bool same(const Resolved& a, const Resolved& b) {
  if (a.exists && b.exists) return a.device == b.device && a.inode == b.inode;
  return a.real == b.real;
}

// `inner` is `outer` or lies somewhere below it.
bool within(const Resolved& inner, const Resolved& outer) {
  if (same(inner, outer)) return true;
  const fs::path rel = inner.real.lexically_relative(outer.real);
  return !rel.empty() && *rel.begin() != "..";
}

}  // namespace

void check_outputs(const std::vector<std::string>& inputs, const std::vector<Output>& outputs) {
  std::vector<Resolved> in;
  for (const std::string& p : inputs)
    if (!p.empty()) in.push_back(resolve(p));
  std::vector<std::pair<const Output*, Resolved>> out;
  for (const Output& o : outputs)
    if (!o.path.empty()) out.emplace_back(&o, resolve(o.path));

  for (const auto& [o, r] : out) {
    const std::string name = o->option + " " + o->path;
    for (const Resolved& i : in) {
      if (same(r, i))
        throw InvalidInput(name + ": is the input " + i.given + ", which the output would destroy; choose another " +
                           (o->kind == Output::kFile ? "file name" : "folder"));
      if (i.folder && within(r, i))
        throw InvalidInput(name + ": lies inside the input folder " + i.given + "; write the output elsewhere");
      if (o->kind == Output::kReplacedFolder && within(i, r))
        throw InvalidInput(name + ": holds the input " + i.given + " and would be replaced whole; choose another folder");
    }
  }
  for (size_t a = 0; a < out.size(); ++a)
    for (size_t b = a + 1; b < out.size(); ++b)
      if (same(out[a].second, out[b].second))
        throw InvalidInput(out[a].first->option + " " + out[a].first->path + " and " + out[b].first->option + " " +
                           out[b].first->path + " are the same file; give each output its own name");
  // Last, so that a clash is named before a missing folder: the place each
  // file output goes can be written (a probe, removed at once).
  for (const auto& [o, r] : out)
    if (o->kind == Output::kFile) check_output_path(o->path);
}

void check_input_file(const std::string& option, const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0)
    throw InvalidInput(option + " " + path + ": " + open_error(errno));
  if (S_ISDIR(st.st_mode)) throw InvalidInput(option + " " + path + ": is a folder, expected a file");
  if (access(path.c_str(), R_OK) != 0) throw InvalidInput(option + " " + path + ": cannot be read (permission denied)");
}

void check_program(const std::string& program, const std::string& needed_for) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  for (size_t from = 0; from <= dirs.size();) {
    const size_t to = std::min(dirs.find(':', from), dirs.size());
    const std::string dir = to > from ? dirs.substr(from, to - from) : ".";
    if (access((dir + "/" + program).c_str(), X_OK) == 0) return;
    from = to + 1;
  }
  throw InvalidInput(program + " is not on PATH; it is needed for " + needed_for + " (Debian: apt-get install " +
                     program + ")");
}

std::string shell_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

void check_extension(const std::string& option, const std::string& path, const std::vector<std::string>& extensions) {
  const std::string name = fs::path(path).filename().string();
  std::string list;
  for (const std::string& e : extensions) {
    list += (list.empty() ? "" : " or ") + e;
    if (name == e)
      throw InvalidInput(option + " " + path + ": names only the extension; give the file a name, for example take" + e);
    if (name.size() > e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0) return;
  }
  throw InvalidInput(option + " " + path + ": the output must end in " + list);
}

}  // namespace a2b::cli
