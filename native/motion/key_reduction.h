// Key reduction: a baked channel (a key on every frame) thinned to the keys an
// animator can edit, within a stated tolerance, for the Blender add-on and the
// CLI's glTF alike (one implementation, reached from Python through _a2b).
//
// A channel group is the components keyed together: a bone's rotation
// quaternion (w, x, y, z) or a location (x, y, z). Keys are kept by
// Ramer–Douglas–Peucker over time: between two kept keys the curve is what
// the key's interpolation makes of them, the frame where it strays furthest
// from the baked values becomes a key if that is beyond the tolerance, and so
// on. Interpolation is linear, or Bezier as cubic Hermite segments whose
// tangents are the baked curve's own slopes at the kept keys (central
// differences): written as Bezier handles a third of the way to the next key
// (in frames), Blender and glTF's CUBICSPLINE evaluate exactly these cubics.
// Linear rotations are interpolated per component (Blender's F-curves) or,
// with `spherical`, by slerp (glTF's LINEAR rotation sampler).
// Rotation deviation is the angle between the baked and the interpolated
// (normalised) quaternion; location deviation is the distance. "On twos"
// keeps keys on every second frame only (from the first); the deviation is
// still measured on every frame. A component that never moves (within the
// tolerance) is reported constant, so that its F-curve can be dropped.
#pragma once

#include <cstdint>
#include <vector>

namespace a2b::motion {

struct KeyReductionOptions {
  double tolerance_degrees = 0.5;   // rotations: [0, 90]; 0 keeps every key a step allows
  double tolerance_distance = 1e-4; // locations, scene units (metres): ≥ 0
  bool bezier = true;               // false: linear between keys
  bool spherical = false;           // linear rotations by slerp (glTF), not per component (Blender)
  int step = 1;                     // 1: keys on ones, 2: on twos (1 … 8)
  bool drop_constant = true;        // report components that never move as constant
};

// The result for one channel group of F frames and n components.
struct ReducedKeys {
  std::vector<int64_t> keys;        // indices of the kept frames, ascending, first and last included
  std::vector<double> slopes;       // [keys × n]: per-frame-index slope at each kept key (Bezier), else 0
  std::vector<bool> constant;       // [n]: the component never moves (drop its F-curve)
  double max_deviation = 0;         // over every frame: degrees (rotation) or distance (location)
};

// Thins a rotation track `q` [F × 4] (w, x, y, z or x, y, z, w: the deviation
// does not depend on the order; sign-continuous, as the bake writes it). Throws InvalidInput on bad options or a non-finite value.
ReducedKeys reduce_rotation_keys(const std::vector<double>& q, int64_t F, const KeyReductionOptions& options);

// Thins a location (or any vector) track `v` [F × n].
ReducedKeys reduce_vector_keys(const std::vector<double>& v, int64_t F, int n, const KeyReductionOptions& options);

}  // namespace a2b::motion
