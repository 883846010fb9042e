// Training chunks (paper §3.3): the training sequences cut into chunks of
// seq_len steps, split 80/20 by a seeded shuffle of whole pieces, and the mini-batches
// assembled from them with the delay applied to the targets.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "common/splitmix64.h"
#include "train/dataset.h"
#include "train/lstm_train.h"

namespace a2b::train {

// Fisher–Yates driven by splitmix64 from `seed`.
template <class T>
void shuffle(std::vector<T>& v, uint64_t seed) {
  uint64_t s = seed;
  for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[splitmix64(s) % i]);
}

struct ChunkRef {
  int seq;
  int64_t start;
};

struct ChunkSplit {
  std::vector<ChunkRef> train, validation;
};

// Every whole chunk of `steps` steps of the non-test sequences, grouped by piece
// (Sequence::piece): the pieces shuffled by `seed`, and pieces validate until
// they hold round(n · val_fraction) chunks (at least one piece, never all); a
// piece is on one side only. A dataset of one piece splits its chunks instead,
// as every dataset does with `whole_pieces` false: the chunks shuffled by
// `seed`, the last round(n · val_fraction) validating. Throws InvalidInput
// naming the dataset when fewer than 2 chunks exist.
ChunkSplit split_chunks(const Dataset& data, int steps, double val_fraction, uint64_t seed, bool whole_pieces = true);

// Normalised inputs and targets of every sequence, as the batches read them.
struct Prepared {
  int input = 0, k = 0;                  // widths of a step of x and of y
  std::vector<std::vector<float>> x, y;  // per sequence: [steps × input], [steps × k]
};

// Batch of list[begin, end): x[τ] at step a + τ, target[τ] = pose at a + τ − d,
// masked out for τ < d.
void fill_batch(const Prepared& p, const std::vector<ChunkRef>& list, size_t begin, size_t end, int steps, int d,
                Batch& b);

}  // namespace a2b::train
