#include "model/safetensors.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/limits.h"
#include "common/open_error.h"

namespace a2b {

int64_t Tensor::numel() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

std::string shape_string(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

namespace {

// Little-endian hosts only (x86-64, arm64); asserted at compile time.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "a2b reads safetensors on little-endian hosts");

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw ModelFormatError(path + ": " + what);
}

// A tensor's bytes within the data that follows the header.
struct Range {
  uint64_t begin, end;
  std::string name;
};

// The checked header: metadata, tensors with their shapes (data not yet
// read) and where each tensor's data lies, sorted by position.
struct Layout {
  SafeTensors file;
  std::vector<Range> ranges;
};

// The header's length from the first 8 bytes, checked against the file size.
uint64_t header_length(const unsigned char* len_bytes, uint64_t file_size, const std::string& path) {
  if (file_size > limits::kMaxModelFileBytes)
    fail(path, "is " + std::to_string(file_size) + " bytes; a2b reads model files of at most " +
                   std::to_string(limits::kMaxModelFileBytes) + " bytes");
  if (file_size < 8) fail(path, "is not a safetensors file (" + std::to_string(file_size) + " bytes, too short for a header)");
  uint64_t header_len = 0;
  for (int i = 7; i >= 0; --i) header_len = (header_len << 8) | len_bytes[i];
  if (header_len == 0 || header_len > limits::kMaxSafetensorsHeaderBytes)
    fail(path, "is not a safetensors file a2b reads (header length " + std::to_string(header_len) +
                   ", expected 1 to " + std::to_string(limits::kMaxSafetensorsHeaderBytes) + " bytes)");
  if (header_len > file_size - 8)
    fail(path, "is truncated: the header needs " + std::to_string(header_len) + " bytes but the file has " +
                   std::to_string(file_size - 8) + " after the length");
  return header_len;
}

// Checks the JSON header of a file whose data part is `data_size` bytes:
// every dtype, shape and byte range, before any tensor is allocated.
Layout parse_header(const std::string& header, uint64_t data_size, const std::string& path) {
  if (header[0] != '{') fail(path, "is not a safetensors file (the header is not a JSON object)");
  const std::string breach = json_limit_breach(header, limits::kMaxSafetensorsHeaderBytes, "header");
  if (!breach.empty()) fail(path, breach);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(header);
  } catch (const std::exception&) {
    fail(path, "is not a safetensors file (the header is not valid JSON)");
  }
  if (!j.is_object()) fail(path, "is not a safetensors file (the header is not a JSON object)");

  Layout out;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& name = it.key();
    const auto& v = it.value();
    if (name == "__metadata__") {
      if (!v.is_object()) fail(path, "__metadata__ is not a JSON object");
      for (auto m = v.begin(); m != v.end(); ++m) {
        if (!m.value().is_string()) fail(path, "metadata '" + m.key() + "' is not a string");
        out.file.metadata[m.key()] = m.value().get<std::string>();
      }
      continue;
    }
    if (!v.is_object() || !v.contains("dtype") || !v.contains("shape") || !v.contains("data_offsets"))
      fail(path, "tensor '" + name + "' lacks dtype, shape or data_offsets");
    if (!v["dtype"].is_string()) fail(path, "tensor '" + name + "' has a dtype that is not a string");
    const std::string dtype = v["dtype"].get<std::string>();
    if (dtype != "F32") fail(path, "tensor '" + name + "' has dtype " + dtype + ", expected F32");
    Tensor t;
    if (!v["shape"].is_array()) fail(path, "tensor '" + name + "' has a shape that is not a list");
    if (v["shape"].size() > limits::kMaxTensorRank)
      fail(path, "tensor '" + name + "' has " + std::to_string(v["shape"].size()) + " dimensions; a2b reads at most " +
                     std::to_string(limits::kMaxTensorRank));
    // The product of the non-zero dimensions is bounded by the data's size as
    // it is formed, so neither it nor Tensor::numel() can overflow.
    uint64_t nonzero = 1;
    bool empty = false;
    for (const auto& d : v["shape"]) {
      if (!d.is_number_integer() || d.get<int64_t>() < 0)
        fail(path, "tensor '" + name + "' has an invalid shape " + v["shape"].dump());
      t.shape.push_back(d.get<int64_t>());
      if (t.shape.back() == 0) empty = true;
      else if (t.shape.back() > static_cast<int64_t>(data_size) || (nonzero *= t.shape.back()) > data_size)
        fail(path, "tensor '" + name + "' has shape " + v["shape"].dump() + ", more values than the " +
                       std::to_string(data_size) + " bytes of data hold");
    }
    const uint64_t count = empty ? 0 : nonzero;
    const auto& off = v["data_offsets"];
    if (!off.is_array() || off.size() != 2 || !off[0].is_number_unsigned() || !off[1].is_number_unsigned())
      fail(path, "tensor '" + name + "' has invalid data_offsets " + off.dump());
    const uint64_t b = off[0].get<uint64_t>(), e = off[1].get<uint64_t>();
    if (b > e) fail(path, "tensor '" + name + "' has data_offsets that end before they begin");
    if (e > data_size)
      fail(path, "is truncated: tensor '" + name + "' ends at byte " + std::to_string(e) + " of the data but only " +
                     std::to_string(data_size) + " bytes follow the header");
    if (e - b != count * 4)
      fail(path, "tensor '" + name + "' has shape " + shape_string(t.shape) + " (" + std::to_string(count * 4) +
                     " bytes) but data_offsets span " + std::to_string(e - b) + " bytes");
    out.ranges.push_back({b, e, name});
    out.file.tensors.emplace(name, std::move(t));
  }
  std::sort(out.ranges.begin(), out.ranges.end(), [](const Range& x, const Range& y) { return x.begin < y.begin; });
  for (size_t i = 1; i < out.ranges.size(); ++i)
    if (out.ranges[i].begin < out.ranges[i - 1].end)
      fail(path, "tensors '" + out.ranges[i - 1].name + "' and '" + out.ranges[i].name + "' overlap in the data");
  return out;
}

}  // namespace

SafeTensors read_safetensors(const std::string& path) {
  if (const std::string why = not_a_file(path); !why.empty()) fail(path, why);  // a FIFO would block the open
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) fail(path, "cannot open the model file (" + open_error(errno) + ")");
  const auto file_size = static_cast<uint64_t>(in.tellg());
  in.seekg(0);
  unsigned char len_bytes[8] = {0};
  in.read(reinterpret_cast<char*>(len_bytes), 8);
  const uint64_t header_len = header_length(len_bytes, file_size, path);
  std::string header(header_len, '\0');
  in.read(header.data(), static_cast<std::streamsize>(header_len));
  Layout layout = parse_header(header, file_size - 8 - header_len, path);
  // Everything is checked: now read.
  for (const Range& r : layout.ranges) {
    Tensor& t = layout.file.tensors[r.name];
    t.data.resize((r.end - r.begin) / 4);
    in.seekg(static_cast<std::streamoff>(8 + header_len + r.begin));
    if (!in.read(reinterpret_cast<char*>(t.data.data()), static_cast<std::streamsize>(r.end - r.begin)))
      fail(path, "is truncated while reading tensor '" + r.name + "'");
  }
  return std::move(layout.file);
}

SafeTensors parse_safetensors(const std::string& bytes, const std::string& name) {
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const uint64_t header_len = header_length(data, bytes.size(), name);
  Layout layout = parse_header(bytes.substr(8, header_len), bytes.size() - 8 - header_len, name);
  for (const Range& r : layout.ranges) {
    Tensor& t = layout.file.tensors[r.name];
    t.data.resize((r.end - r.begin) / 4);
    if (!t.data.empty()) std::memcpy(t.data.data(), data + 8 + header_len + r.begin, r.end - r.begin);
  }
  return std::move(layout.file);
}

void write_safetensors(const std::string& path, const SafeTensors& file) {
  nlohmann::json j = nlohmann::json::object();
  uint64_t offset = 0;
  for (const auto& [name, t] : file.tensors) {
    const uint64_t bytes = static_cast<uint64_t>(t.numel()) * 4;
    if (t.data.size() != static_cast<size_t>(t.numel()))
      throw Error(path + ": tensor '" + name + "' has " + std::to_string(t.data.size()) + " values for shape " +
                  shape_string(t.shape));
    j[name] = {{"dtype", "F32"}, {"shape", t.shape}, {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
  }
  if (!file.metadata.empty()) j["__metadata__"] = file.metadata;
  std::string header = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);  // paths need not be UTF-8
  header.append((8 - (header.size() + 8) % 8) % 8, ' ');  // data starts 8-byte aligned
  unsigned char len[8];
  for (int i = 0; i < 8; ++i) len[i] = static_cast<unsigned char>((uint64_t(header.size()) >> (8 * i)) & 0xff);
  AtomicFile out(path);
  out.write(len, 8);
  out.write(header);
  for (const auto& [name, t] : file.tensors) out.write(t.data.data(), t.data.size() * 4);
  out.commit();
}

}  // namespace a2b
