// What every command checks about its files before it does any work (issue
// 17): no output may land on an input — the same file, reached through
// symlinks, `..` or a hard link, or a file inside an input folder — and no
// two outputs on each other; a folder that is replaced whole may not hold an
// input either.
#pragma once

#include <string>
#include <vector>

namespace a2b::cli {

struct Output {
  enum Kind {
    kFile,            // one file, written through a temporary + rename
    kFolder,          // a folder the command writes files into
    kReplacedFolder,  // a folder the command replaces whole (so everything in it goes)
  };
  std::string option;  // "-o", "--keypoints-out": named in the message
  std::string path;
  Kind kind = kFile;
};

// Inputs are files or folders; empty paths (an option not given) are skipped
// in both lists. Throws InvalidInput naming the option, the output and the
// input it would destroy.
void check_outputs(const std::vector<std::string>& inputs, const std::vector<Output>& outputs);

// `path` given to `option` is a file that can be read (before a folder is
// made for what it will become).
void check_input_file(const std::string& option, const std::string& path);

// `program` (ffmpeg) is found on $PATH; `needed_for` says what for.
void check_program(const std::string& program, const std::string& needed_for);

// `text` in single quotes for /bin/sh, any quote in it escaped.
std::string shell_quoted(const std::string& text);

// `path` given to `option` must end in one of `extensions` (".glb") and name
// a file besides it: "-o .glb" names only an extension.
void check_extension(const std::string& option, const std::string& path, const std::vector<std::string>& extensions);

}  // namespace a2b::cli
