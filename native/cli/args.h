// A small, strict command-line parser: every option must be known, every
// value well-formed; the error names the option and what was wrong. "--"
// ends the options: what follows is positional even if it starts with "-".
// (`a2b COMMAND --help` is answered in main.cpp, before a command parses.)
#pragma once

#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "common/error.h"

namespace a2b::cli {

class Args {
 public:
  // `flags`: options without a value; `valued`: options taking one value.
  Args(const std::vector<std::string>& argv, const std::set<std::string>& flags,
       const std::set<std::string>& valued) {
    bool options_ended = false;
    for (size_t i = 0; i < argv.size(); ++i) {
      const std::string& a = argv[i];
      if (!options_ended && a == "--") {
        options_ended = true;
      } else if (!options_ended && a.size() > 1 && a[0] == '-' && !is_number(a)) {
        std::string name = a, value;
        const size_t eq = a.find('=');
        if (eq != std::string::npos) {
          name = a.substr(0, eq);
          value = a.substr(eq + 1);
        }
        if (flags.count(name) && eq == std::string::npos) {
          options_[name] = "1";
        } else if (valued.count(name)) {
          if (eq == std::string::npos) {
            if (i + 1 >= argv.size()) throw InvalidInput("option " + name + " needs a value");
            value = argv[++i];
          }
          options_[name] = value;
        } else {
          throw InvalidInput("unknown option " + name);
        }
      } else {
        positional_.push_back(a);
      }
    }
  }

  bool has(const std::string& name) const { return options_.count(name) > 0; }
  std::string get(const std::string& name, const std::string& fallback = "") const {
    auto it = options_.find(name);
    return it == options_.end() ? fallback : it->second;
  }
  double number(const std::string& name, double fallback, double lo, double hi) const {
    if (!has(name)) return fallback;
    const std::string v = get(name);
    double x = 0;
    size_t used = 0;
    try {
      x = std::stod(v, &used);
    } catch (...) {
      used = 0;
    }
    if (used != v.size() || v.empty()) throw InvalidInput("option " + name + ": '" + v + "' is not a number");
    if (!(x >= lo && x <= hi))
      throw InvalidInput("option " + name + ": " + v + " is outside [" + trim(lo) + ", " + trim(hi) + "]");
    return x;
  }
  // The value of an option that takes one of a fixed set of words, or
  // `fallback` when it is not given (the one home of "is not one of").
  std::string choice(const std::string& name, const std::string& fallback,
                     const std::vector<std::string>& choices) const {
    if (!has(name)) return fallback;
    const std::string v = get(name);
    for (const std::string& c : choices)
      if (v == c) return v;
    std::string list;
    for (const std::string& c : choices) list += (list.empty() ? "" : ", ") + c;
    throw InvalidInput("option " + name + ": '" + v + "' is not one of " + list);
  }
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  static bool is_number(const std::string& s) {
    return s.size() > 1 && (std::isdigit(static_cast<unsigned char>(s[1])) || s[1] == '.');
  }
  static std::string trim(double v) {  // 0.1, 43.2, 1e-07: the bound as it was written
    char s[32];
    std::snprintf(s, sizeof s, "%.10g", v);
    return s;
  }
  std::map<std::string, std::string> options_;
  std::vector<std::string> positional_;
};

// --smoothing HZ|none, the cut-off of the zero-phase low-pass of the keypoint
// stream (motion.h): `none` or `off` is 0; a number must lie in [0.5, 43.2]
// (0 is not "none": say none; far below 0.5 Hz the filter's padding outgrows
// any clip and freezes it; 43.2 is 0.45 of the 96 Hz stream's rate).
inline double smoothing_option(const Args& args, double fallback_hz) {
  const std::string v = args.get("--smoothing");
  if (v == "none" || v == "off") return 0;
  return args.number("--smoothing", fallback_hz, 0.5, 43.2);
}

}  // namespace a2b::cli
