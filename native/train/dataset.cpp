#include "train/dataset.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/limits.h"
#include "common/npy.h"
#include "model/model.h"

namespace a2b::train {

namespace {

void fnv1a(uint64_t& h, const std::string& bytes) {
  for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ull;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInput(path + ": cannot open the file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

Dataset read_dataset(const std::string& folder) {
  namespace fs = std::filesystem;
  const std::string index = (fs::path(folder) / "index.json").string();
  if (!fs::is_directory(folder)) throw InvalidInput(folder + ": the dataset folder does not exist");
  std::string text, why;
  if (!read_whole_file(index, limits::kMaxDatasetIndexBytes, "dataset index", text, why))
    throw InvalidInput(index + ": " + why);
  uint64_t h = 0xcbf29ce484222325ull;
  fnv1a(h, text);
  why = json_limit_breach(text, limits::kMaxDatasetIndexBytes, "dataset index");
  if (!why.empty()) throw InvalidInput(index + ": " + why);
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) throw InvalidInput(index + ": not valid JSON");
  if (!j.is_object() || !j.contains("format") || j["format"] != "a2b-dataset")
    throw InvalidInput(index + ": not an a2b dataset index (\"format\" must be \"a2b-dataset\")");
  if (!j.contains("version") || j["version"] != 1)
    throw InvalidInput(index + ": unknown dataset version " + (j.contains("version") ? j["version"].dump() : "(none)"));
  if (!j.contains("frame_rate") || j["frame_rate"] != 96)
    throw InvalidInput(index + ": frame_rate is " + (j.contains("frame_rate") ? j["frame_rate"].dump() : "(none)") +
                       ", expected 96");
  Dataset d;
  if (j.contains("features")) d.features = features::from_json(j["features"].dump(), index);
  const int dim = d.features.dim();
  d.path = folder;
  try {
    d.instrument = j.value("instrument", "");
    if (!j.contains("sequences") || !j["sequences"].is_array() || j["sequences"].empty())
      throw InvalidInput(index + ": \"sequences\" must be a non-empty list");
    for (const auto& s : j["sequences"]) {
      Sequence q;
      q.name = s.value("name", "");
      const std::string split = s.value("split", "train");
      if (split != "train" && split != "test")
        throw InvalidInput(index + ": sequence '" + q.name + "' has split '" + split + "', expected train or test");
      q.test = split == "test";
      q.piece = s.value("piece", q.name);
      const std::string fp = (fs::path(folder) / s.value("features", "")).string();
      const std::string kp = (fs::path(folder) / s.value("keypoints", "")).string();
      NpyArray f = read_npy(fp), k = read_npy(kp);
      if (f.shape.size() != 2 || f.shape[1] != size_t(dim))
        throw InvalidInput(fp + ": " + d.features.name() + " features must be [T, " + std::to_string(dim) + "], got " +
                           (f.shape.size() == 2 ? "[T, " + std::to_string(f.shape[1]) + "]"
                                                : std::to_string(f.shape.size()) + "-D"));
      if (k.shape.size() != 3 || k.shape[1] != 50 || k.shape[2] != 2)
        throw InvalidInput(kp + ": keypoints must be [T, 50, 2]");
      if (k.shape[0] != f.shape[0])
        throw InvalidInput(kp + ": has " + std::to_string(k.shape[0]) + " steps but the features have " +
                           std::to_string(f.shape[0]));
      for (const NpyArray* a : {&f, &k})
        for (float v : a->data)
          if (!std::isfinite(v)) throw InvalidInput((a == &f ? fp : kp) + ": contains NaN or Inf");
      fnv1a(h, slurp(fp));
      fnv1a(h, slurp(kp));
      q.steps = static_cast<int64_t>(f.shape[0]);
      q.features = std::move(f.data);
      q.keypoints = std::move(k.data);
      d.sequences.push_back(std::move(q));
    }
  } catch (const nlohmann::json::exception& e) {  // a field of the wrong type
    throw InvalidInput(index + ": " + e.what());
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  d.hash = buf;
  return d;
}

void write_dataset(const std::string& folder, const Dataset& d) {
  namespace fs = std::filesystem;
  fs::create_directories(folder);
  nlohmann::json j = {{"format", "a2b-dataset"}, {"version", 1}, {"frame_rate", 96}};
  if (!d.instrument.empty()) j["instrument"] = d.instrument;
  j["features"] = nlohmann::json::parse(d.features.to_json());
  j["sequences"] = nlohmann::json::array();
  for (const Sequence& s : d.sequences) {
    const std::string f = s.name + ".features.npy", k = s.name + ".keypoints.npy";
    write_npy((fs::path(folder) / f).string(), s.features.data(), {size_t(s.steps), size_t(d.features.dim())});
    write_npy((fs::path(folder) / k).string(), s.keypoints.data(), {size_t(s.steps), 50, 2});
    j["sequences"].push_back({{"name", s.name}, {"features", f}, {"keypoints", k}, {"split", s.test ? "test" : "train"}});
    if (!s.piece.empty() && s.piece != s.name) j["sequences"].back()["piece"] = s.piece;
  }
  AtomicFile out((fs::path(folder) / "index.json").string());
  out.write(j.dump(2) + "\n");
  out.commit();
}

}  // namespace a2b::train
