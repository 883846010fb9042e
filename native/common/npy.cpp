#include "common/npy.h"

#include <cctype>
#include <cstdint>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/limits.h"
#include "common/open_error.h"

namespace a2b {

void write_npy(const std::string& path, const float* data, const std::vector<size_t>& shape) {
  std::string dims;
  size_t count = 1;
  for (size_t d : shape) {
    dims += std::to_string(d) + ",";
    count *= d;
  }
  if (shape.size() > 1) dims.pop_back();  // "(3,)" for 1-D, "(3,28)" otherwise
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + dims + "), }";
  // Magic (6) + version (2) + length (2) + header, padded with spaces to a
  // multiple of 64 and ended by a newline, as the format asks.
  size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  const uint16_t header_len = static_cast<uint16_t>(header.size());

  AtomicFile out(path);
  out.write("\x93NUMPY\x01\x00", 8);
  const unsigned char len_le[2] = {static_cast<unsigned char>(header_len & 0xff),
                                   static_cast<unsigned char>(header_len >> 8)};
  out.write(len_le, 2);
  out.write(header);
  out.write(data, count * sizeof(float));
  out.commit();
}

namespace {

// The header's dtype and shape, checked against the `data_bytes` that follow it.
struct NpyLayout {
  std::vector<size_t> shape;
  bool is_double = false;
  size_t count = 1;
};

// The header's length from the bytes after the magic string (version 1: two
// bytes, versions 2 and 3: four). `prefix` holds the file's first
// min(available, 12) bytes; `start` is set to where the header begins.
uint32_t header_length(const unsigned char* prefix, uint64_t available, const std::string& path, size_t& start) {
  if (available < 10 || std::memcmp(prefix, "\x93NUMPY", 6) != 0) throw InvalidInput(path + ": not a .npy file");
  const bool short_length = prefix[6] == 1;
  start = short_length ? 10 : 12;
  if (available < start) throw InvalidInput(path + ": truncated .npy header");
  const uint32_t len = short_length ? prefix[8] | (prefix[9] << 8)
                                    : prefix[8] | (prefix[9] << 8) | (prefix[10] << 16) | (uint32_t(prefix[11]) << 24);
  if (len > limits::kMaxNpyHeaderBytes)
    throw InvalidInput(path + ": .npy header is " + std::to_string(len) + " bytes; a2b reads at most " +
                       std::to_string(limits::kMaxNpyHeaderBytes));
  if (len > available - start) throw InvalidInput(path + ": truncated .npy header");
  return len;
}

// Where the value of `key` starts in the header's Python dict literal
// ("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 28), }"), or npos.
// Read by hand, not with std::regex, whose backtracking recurses once per
// character and overflows the stack on a long header.
size_t value_of(const std::string& header, const std::string& key) {
  size_t i = header.find("'" + key + "'");
  if (i == std::string::npos) return i;
  i += key.size() + 2;
  while (i < header.size() && std::isspace(static_cast<unsigned char>(header[i]))) ++i;
  if (i == header.size() || header[i] != ':') return std::string::npos;
  ++i;
  while (i < header.size() && std::isspace(static_cast<unsigned char>(header[i]))) ++i;
  return i;
}

NpyLayout parse_header(const std::string& header, uint64_t data_bytes, const std::string& path) {
  NpyLayout out;
  const size_t d = value_of(header, "descr");
  const size_t d_end = d == std::string::npos || d >= header.size() ? std::string::npos : header.find(header[d], d + 1);
  if (d_end == std::string::npos || (header[d] != '\'' && header[d] != '"'))
    throw InvalidInput(path + ": .npy header has no dtype ('descr')");
  std::string descr = header.substr(d + 1, d_end - d - 1);
  if (!descr.empty() && (descr[0] == '<' || descr[0] == '=' || descr[0] == '|')) descr.erase(0, 1);
  if (descr != "f4" && descr != "f8")
    throw InvalidInput(path + ": .npy dtype '" + header.substr(d + 1, d_end - d - 1) +
                       "' is not little-endian float32 or float64");
  out.is_double = descr == "f8";
  const size_t f = value_of(header, "fortran_order");
  if (f != std::string::npos && header.compare(f, 4, "True") == 0)
    throw InvalidInput(path + ": .npy array is in Fortran order; save it C-ordered");
  const size_t open = value_of(header, "shape");
  const size_t close = open == std::string::npos ? open : header.find(')', open);
  if (close == std::string::npos || header[open] != '(') throw InvalidInput(path + ": .npy header has no shape");
  const std::string dims = header.substr(open + 1, close - open - 1);
  const std::string shown = dims.size() > 60 ? dims.substr(0, 57) + "..." : dims;  // for messages
  // The non-zero dimensions' product times the item size stays within the
  // data as it is formed (each factor is checked by division first), so it
  // cannot overflow; a zero dimension makes an empty array.
  uint64_t nonzero = 1;
  bool empty = false, too_big = false;  // too big for the data, unless a zero dimension makes it empty
  const uint64_t item = out.is_double ? 8 : 4;
  for (size_t i = 0; i < dims.size();) {
    if (!std::isdigit(static_cast<unsigned char>(dims[i]))) {
      if (dims[i] != ',' && !std::isspace(static_cast<unsigned char>(dims[i])))
        throw InvalidInput(path + ": .npy shape (" + shown + ") is not a tuple of whole numbers");
      ++i;
      continue;
    }
    size_t end = i;
    while (end < dims.size() && std::isdigit(static_cast<unsigned char>(dims[end]))) ++end;
    if (out.shape.size() == limits::kMaxNpyRank)
      throw InvalidInput(path + ": .npy array has more than " + std::to_string(limits::kMaxNpyRank) +
                         " dimensions; a2b reads at most that many");
    const uint64_t n = end - i > 18 ? UINT64_MAX : std::stoull(dims.substr(i, end - i));
    if (n == 0) empty = true;
    else if (too_big || n > data_bytes / (nonzero * item)) too_big = true;
    else nonzero *= n;
    out.shape.push_back(static_cast<size_t>(n));
    i = end;
  }
  if (too_big && !empty)
    throw InvalidInput(path + ": .npy shape (" + shown + ") needs more than the " + std::to_string(data_bytes) +
                       " bytes of data the file holds");
  out.count = empty ? 0 : static_cast<size_t>(nonzero);
  // A shape of no dimensions, "()", is one value: checked here, as no factor was.
  if (out.count * item > data_bytes) throw InvalidInput(path + ": .npy data is truncated");
  return out;
}

// The array from data in memory (float64 is converted, as numpy would).
void to_floats(const NpyLayout& layout, const char* data, NpyArray& array) {
  array.shape = layout.shape;
  array.data.resize(layout.count);
  if (layout.count == 0) return;
  if (!layout.is_double) {
    std::memcpy(array.data.data(), data, layout.count * 4);
    return;
  }
  for (size_t i = 0; i < layout.count; ++i) {
    double v;
    std::memcpy(&v, data + 8 * i, 8);
    array.data[i] = static_cast<float>(v);
  }
}

}  // namespace

NpyArray read_npy(const std::string& path) {
  if (const std::string why = not_a_file(path); !why.empty()) throw InvalidInput(path + ": " + why);
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InvalidInput(path + ": cannot open the file (" + open_error(errno) + ")");
  const auto file_size = static_cast<uint64_t>(in.tellg());
  in.seekg(0);
  unsigned char prefix[12] = {0};
  in.read(reinterpret_cast<char*>(prefix), 12);
  size_t start = 0;
  const uint32_t header_len = header_length(prefix, file_size, path, start);
  std::string header(header_len, '\0');
  in.seekg(static_cast<std::streamoff>(start));
  if (!in.read(header.data(), header_len)) throw InvalidInput(path + ": truncated .npy header");
  const NpyLayout layout = parse_header(header, file_size - start - header_len, path);
  // The data's size is checked against the file: now read it.
  NpyArray array;
  array.shape = layout.shape;
  array.data.resize(layout.count);
  if (layout.is_double) {
    std::vector<double> tmp(layout.count);
    if (!in.read(reinterpret_cast<char*>(tmp.data()), static_cast<std::streamsize>(layout.count * 8)))
      throw InvalidInput(path + ": .npy data is truncated");
    for (size_t i = 0; i < layout.count; ++i) array.data[i] = static_cast<float>(tmp[i]);
  } else if (!in.read(reinterpret_cast<char*>(array.data.data()), static_cast<std::streamsize>(layout.count * 4))) {
    throw InvalidInput(path + ": .npy data is truncated");
  }
  return array;
}

NpyArray parse_npy(const std::string& bytes, const std::string& name) {
  size_t start = 0;
  const auto* prefix = reinterpret_cast<const unsigned char*>(bytes.data());
  const uint32_t header_len = header_length(prefix, bytes.size(), name, start);
  const NpyLayout layout = parse_header(bytes.substr(start, header_len), bytes.size() - start - header_len, name);
  NpyArray array;
  to_floats(layout, bytes.data() + start + header_len, array);
  return array;
}

}  // namespace a2b
