#include "train/chunks.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"

namespace a2b::train {

ChunkSplit split_chunks(const Dataset& data, int steps, double val_fraction, uint64_t seed) {
  std::vector<ChunkRef> chunks;
  for (int s = 0; s < static_cast<int>(data.sequences.size()); ++s)
    if (!data.sequences[s].test)
      for (int64_t a = 0; a + steps <= data.sequences[s].steps; a += steps) chunks.push_back({s, a});
  if (chunks.size() < 2)
    throw InvalidInput(data.path + ": the training sequences give " + std::to_string(chunks.size()) +
                       " chunks of " + std::to_string(steps) + " steps; at least 2 are needed");
  shuffle(chunks, seed);
  const size_t n_val = std::max<size_t>(1, static_cast<size_t>(std::lround(chunks.size() * val_fraction)));
  ChunkSplit split;
  split.validation.assign(chunks.end() - n_val, chunks.end());
  split.train.assign(chunks.begin(), chunks.end() - n_val);
  return split;
}

void fill_batch(const Prepared& p, const std::vector<ChunkRef>& list, size_t begin, size_t end, int steps, int d,
                Batch& b) {
  const int L = steps, I = p.input, K = p.k;
  b.size = static_cast<int>(end - begin), b.steps = L;
  b.x.resize(size_t(b.size) * L * I), b.target.assign(size_t(b.size) * L * K, 0.f), b.mask.assign(size_t(b.size) * L, 0.f);
  for (size_t i = begin; i < end; ++i) {
    const ChunkRef& c = list[i];
    const size_t r = i - begin;
    std::copy_n(p.x[c.seq].begin() + c.start * I, size_t(L) * I, b.x.begin() + r * L * I);
    for (int t = d; t < L; ++t) {
      std::copy_n(p.y[c.seq].begin() + (c.start + t - d) * K, K, b.target.begin() + (r * L + t) * K);
      b.mask[r * L + t] = 1;
    }
  }
}

}  // namespace a2b::train
