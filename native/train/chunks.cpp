#include "train/chunks.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "common/error.h"

namespace a2b::train {

// Validation holds out whole pieces, not chunks: a chunk of a piece whose other
// chunks (or other renders) are trained on measures how well the model recalls
// that piece, and a bake plays music the model has never heard. Without
// whole_pieces every chunk is a piece of its own: the split before session 15,
// chunk for chunk.
ChunkSplit split_chunks(const Dataset& data, int steps, double val_fraction, uint64_t seed, bool whole_pieces) {
  std::map<std::string, std::vector<ChunkRef>> by_piece;
  size_t total = 0;
  for (int s = 0; s < static_cast<int>(data.sequences.size()); ++s) {
    const Sequence& q = data.sequences[s];
    if (q.test) continue;
    std::vector<ChunkRef>& piece = by_piece[!whole_pieces ? "" : q.piece.empty() ? q.name : q.piece];
    for (int64_t a = 0; a + steps <= q.steps; a += steps) piece.push_back({s, a}), ++total;
  }
  std::vector<std::vector<ChunkRef>> pieces;
  for (auto& [name, chunks] : by_piece)
    if (!chunks.empty()) pieces.push_back(std::move(chunks));
  if (total < 2)
    throw InvalidInput(data.path + ": the training sequences give " + std::to_string(total) + " chunks of " +
                       std::to_string(steps) + " steps; at least 2 are needed");
  if (pieces.size() == 1) {  // one recording, or chunks asked for: each chunk is a piece
    std::vector<std::vector<ChunkRef>> chunks;
    for (const ChunkRef& c : pieces[0]) chunks.push_back({c});
    pieces.swap(chunks);
  }
  shuffle(pieces, seed);
  // Pieces from the end of the shuffle validate until they hold round(n · val_fraction)
  // chunks (at least one piece; never all of them).
  const size_t wanted = std::max<size_t>(1, static_cast<size_t>(std::lround(total * val_fraction)));
  size_t first = pieces.size(), held = 0;
  while (first > 1 && held < wanted) held += pieces[--first].size();
  ChunkSplit split;
  for (size_t i = 0; i < pieces.size(); ++i) {
    std::vector<ChunkRef>& side = i < first ? split.train : split.validation;
    side.insert(side.end(), pieces[i].begin(), pieces[i].end());
  }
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
