// safetensors files (https://github.com/huggingface/safetensors): an 8-byte
// little-endian header length N, N bytes of JSON naming each tensor's dtype,
// shape and byte range, then the raw little-endian data. a2b stores float32
// tensors only, plus the string map "__metadata__" (DESIGN.md, "Model file").
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace a2b {

struct Tensor {
  std::vector<int64_t> shape;
  std::vector<float> data;  // row-major, product(shape) values
  int64_t numel() const;
};

struct SafeTensors {
  std::map<std::string, Tensor> tensors;
  std::map<std::string, std::string> metadata;
};

// "[15, 200]"
std::string shape_string(const std::vector<int64_t>& shape);

// Reads and validates the container: the header length against the file size,
// the JSON, every dtype (F32 only), shape and byte range (inside the data,
// matching the shape, not overlapping) and the limits of common/limits.h.
// Checks happen before anything large is allocated. Throws ModelFormatError
// whose message starts with `path`.
SafeTensors read_safetensors(const std::string& path);
// The same checks on a file held in memory; `name` stands for it in messages.
SafeTensors parse_safetensors(const std::string& bytes, const std::string& name);

// Writes atomically (AtomicFile); tensors in name order, data 8-byte aligned.
void write_safetensors(const std::string& path, const SafeTensors& file);

}  // namespace a2b
