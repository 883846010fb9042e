// Several bakes at once (`a2b bake A.flac B.flac … --jobs N`): N run in
// parallel, each into its own output through a temporary + rename; one that
// fails prints its one sentence and the others go on. A progress bar on a
// terminal, one line per finished input when stderr is not one, nothing but
// warnings and errors with `quiet`.
#pragma once

#include <vector>

#include "pipeline/bake.h"

namespace a2b::cli {

// Bakes every job, `parallel` at a time. Returns the exit status: 0 when all
// finished, 1 when one failed (3 when one met an internal error).
int run_bakes(const std::vector<BakeOptions>& bakes, int parallel, bool quiet);

// The parallel bakes a machine runs well: its hardware threads over the
// threads each bake uses, at least one, at most one per input.
int default_parallel_bakes(size_t inputs, int threads_per_bake);

}  // namespace a2b::cli
