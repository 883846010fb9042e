#include "common/npy.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <regex>

#include "common/atomic_file.h"
#include "common/error.h"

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

NpyArray read_npy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput(path + ": cannot open the file");
  char magic[8];
  if (!in.read(magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0)
    throw InvalidInput(path + ": not a .npy file");
  uint32_t header_len = 0;
  if (magic[6] == 1) {
    unsigned char b[2];
    if (!in.read(reinterpret_cast<char*>(b), 2)) throw InvalidInput(path + ": truncated .npy header");
    header_len = b[0] | (b[1] << 8);
  } else {
    unsigned char b[4];
    if (!in.read(reinterpret_cast<char*>(b), 4)) throw InvalidInput(path + ": truncated .npy header");
    header_len = b[0] | (b[1] << 8) | (b[2] << 16) | (uint32_t(b[3]) << 24);
  }
  if (header_len > (1u << 20)) throw InvalidInput(path + ": .npy header is too long");
  std::string header(header_len, '\0');
  if (!in.read(header.data(), header_len)) throw InvalidInput(path + ": truncated .npy header");

  std::smatch m;
  if (!std::regex_search(header, m, std::regex("'descr':\\s*'([<>|=]?)([fi])(\\d)'")))
    throw InvalidInput(path + ": .npy dtype is not a float type");
  const bool is_double = m[3] == "8";
  if (m[2] != "f" || !(m[3] == "4" || m[3] == "8") || m[1] == ">")
    throw InvalidInput(path + ": .npy dtype must be little-endian float32 or float64");
  if (std::regex_search(header, std::regex("'fortran_order':\\s*True")))
    throw InvalidInput(path + ": .npy array is in Fortran order; save it C-ordered");
  if (!std::regex_search(header, m, std::regex("'shape':\\s*\\(([^)]*)\\)")))
    throw InvalidInput(path + ": .npy header has no shape");
  NpyArray array;
  std::string dims = m[1];
  std::regex number("\\d+");
  size_t count = 1;
  for (auto it = std::sregex_iterator(dims.begin(), dims.end(), number); it != std::sregex_iterator(); ++it) {
    array.shape.push_back(std::stoull(it->str()));
    count *= array.shape.back();
  }
  array.data.resize(count);
  if (is_double) {
    std::vector<double> tmp(count);
    if (!in.read(reinterpret_cast<char*>(tmp.data()), count * 8))
      throw InvalidInput(path + ": .npy data is truncated");
    for (size_t i = 0; i < count; ++i) array.data[i] = static_cast<float>(tmp[i]);
  } else if (!in.read(reinterpret_cast<char*>(array.data.data()), count * 4)) {
    throw InvalidInput(path + ": .npy data is truncated");
  }
  return array;
}

}  // namespace a2b
