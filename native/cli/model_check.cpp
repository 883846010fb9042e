#include "cli/model_check.h"

#include "common/error.h"
#include "model/safetensors.h"

namespace a2b::cli {

std::string check_model_instrument(const std::string& model_path, const std::string& wanted) {
  const SafeTensors file = read_safetensors(model_path);
  const auto it = file.metadata.find("instrument");
  if (it == file.metadata.end() || it->second.empty())
    throw InvalidInput(model_path + ": the model's metadata names no instrument (expected piano or violin); "
                       "a2b train writes it");
  const std::string& instrument = it->second;
  if (instrument != "piano" && instrument != "violin")
    throw InvalidInput(model_path + ": the model's instrument '" + instrument + "' is not one of piano, violin");
  if (!wanted.empty() && instrument != wanted)
    throw InvalidInput(model_path + ": a " + instrument + " model cannot bake the " + wanted +
                       " (--instrument " + wanted + "); pass a " + wanted + " model with --model");
  return instrument;
}

}  // namespace a2b::cli
