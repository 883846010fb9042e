// NumPy .npy files (format 1.0, little-endian float32, C order): the array
// format a2b writes for features and keypoints, readable by numpy.load.
#pragma once

#include <string>
#include <vector>

namespace a2b {

// Writes `data` (row-major, product(shape) floats) atomically to `path`.
void write_npy(const std::string& path, const float* data, const std::vector<size_t>& shape);

struct NpyArray {
  std::vector<size_t> shape;
  std::vector<float> data;
};

// Reads a float32 (or float64, converted) C-order .npy file; throws InvalidInput
// naming the file when it is not one.
// The shape's size is checked against the file's before anything is allocated.
NpyArray read_npy(const std::string& path);
// The same for a file held in memory; `name` stands for it in messages.
NpyArray parse_npy(const std::string& bytes, const std::string& name);

}  // namespace a2b
