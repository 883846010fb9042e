#include "model/safetensors.h"

#include <algorithm>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/error.h"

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

constexpr uint64_t kMaxHeader = 100u << 20;  // safetensors' own limit is 100 MB

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw ModelFormatError(path + ": " + what);
}

}  // namespace

SafeTensors read_safetensors(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) fail(path, "cannot open the model file");
  const auto file_size = static_cast<uint64_t>(in.tellg());
  in.seekg(0);
  if (file_size < 8) fail(path, "is not a safetensors file (" + std::to_string(file_size) + " bytes, too short for a header)");
  unsigned char len_bytes[8];
  in.read(reinterpret_cast<char*>(len_bytes), 8);
  uint64_t header_len = 0;
  for (int i = 7; i >= 0; --i) header_len = (header_len << 8) | len_bytes[i];
  if (header_len == 0 || header_len > kMaxHeader)
    fail(path, "is not a safetensors file (header length " + std::to_string(header_len) + " is implausible)");
  if (header_len > file_size - 8)
    fail(path, "is truncated: the header needs " + std::to_string(header_len) + " bytes but the file has " +
                   std::to_string(file_size - 8) + " after the length");
  std::string header(header_len, '\0');
  in.read(header.data(), static_cast<std::streamsize>(header_len));
  if (header[0] != '{') fail(path, "is not a safetensors file (the header is not a JSON object)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(header);
  } catch (const std::exception&) {
    fail(path, "is not a safetensors file (the header is not valid JSON)");
  }
  if (!j.is_object()) fail(path, "is not a safetensors file (the header is not a JSON object)");
  const uint64_t data_size = file_size - 8 - header_len;

  SafeTensors out;
  struct Range {
    uint64_t begin, end;
    std::string name;
  };
  std::vector<Range> ranges;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& name = it.key();
    const auto& v = it.value();
    if (name == "__metadata__") {
      if (!v.is_object()) fail(path, "__metadata__ is not a JSON object");
      for (auto m = v.begin(); m != v.end(); ++m) {
        if (!m.value().is_string()) fail(path, "metadata '" + m.key() + "' is not a string");
        out.metadata[m.key()] = m.value().get<std::string>();
      }
      continue;
    }
    if (!v.is_object() || !v.contains("dtype") || !v.contains("shape") || !v.contains("data_offsets"))
      fail(path, "tensor '" + name + "' lacks dtype, shape or data_offsets");
    if (!v["dtype"].is_string()) fail(path, "tensor '" + name + "' has a dtype that is not a string");
    const std::string dtype = v["dtype"].get<std::string>();
    if (dtype != "F32") fail(path, "tensor '" + name + "' has dtype " + dtype + ", expected F32");
    Tensor t;
    uint64_t count = 1;
    if (!v["shape"].is_array()) fail(path, "tensor '" + name + "' has a shape that is not a list");
    for (const auto& d : v["shape"]) {
      if (!d.is_number_integer() || d.get<int64_t>() < 0 || d.get<int64_t>() > (int64_t(1) << 32))
        fail(path, "tensor '" + name + "' has an invalid shape " + v["shape"].dump());
      t.shape.push_back(d.get<int64_t>());
      count *= static_cast<uint64_t>(t.shape.back());
      if (count > (uint64_t(1) << 34)) fail(path, "tensor '" + name + "' is implausibly large");
    }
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
    ranges.push_back({b, e, name});
    out.tensors.emplace(name, std::move(t));
  }
  std::sort(ranges.begin(), ranges.end(), [](const Range& x, const Range& y) { return x.begin < y.begin; });
  for (size_t i = 1; i < ranges.size(); ++i)
    if (ranges[i].begin < ranges[i - 1].end)
      fail(path, "tensors '" + ranges[i - 1].name + "' and '" + ranges[i].name + "' overlap in the data");
  // Everything is checked: now read.
  for (const Range& r : ranges) {
    Tensor& t = out.tensors[r.name];
    t.data.resize((r.end - r.begin) / 4);
    in.seekg(static_cast<std::streamoff>(8 + header_len + r.begin));
    if (!in.read(reinterpret_cast<char*>(t.data.data()), static_cast<std::streamsize>(r.end - r.begin)))
      fail(path, "is truncated while reading tensor '" + r.name + "'");
  }
  return out;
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
  std::string header = j.dump();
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
