#include "common/utf8.h"

#include <nlohmann/json.hpp>

namespace a2b {

std::string json_string(const std::string& text) {
  return nlohmann::json(text).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string valid_utf8(const std::string& text) { return nlohmann::json::parse(json_string(text)).get<std::string>(); }

}  // namespace a2b
