// File names are bytes on Linux, JSON strings are UTF-8 (issue 17): a name
// that is not valid UTF-8 (a Latin-1 "café.wav") goes into a2b's JSON with
// each invalid byte replaced by U+FFFD, as nlohmann::json's "replace" error
// handler does, instead of stopping the writer.
#pragma once

#include <string>

namespace a2b {

// `text` with every byte that is not part of a valid UTF-8 sequence replaced
// by U+FFFD; valid text is returned unchanged.
std::string valid_utf8(const std::string& text);

// `text` as a JSON string literal, quotes included, after valid_utf8().
std::string json_string(const std::string& text);

}  // namespace a2b
