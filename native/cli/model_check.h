// The instrument a model was trained for, checked by `a2b bake` and `a2b
// predict` before any work (issue 17), as `a2b eval` checks it against its
// dataset: a violin model does not bake a pianist.
#pragma once

#include <string>

namespace a2b::cli {

// Reads the model's metadata; throws InvalidInput naming the file when its
// "instrument" is missing, is not one a2b knows, or (when `wanted` is not
// empty) is not `wanted`. Returns the model's instrument.
std::string check_model_instrument(const std::string& model_path, const std::string& wanted);

}  // namespace a2b::cli
