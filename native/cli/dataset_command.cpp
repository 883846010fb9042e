// a2b dataset: take folders (OpenPose JSON + sidecar + audio) → the dataset
// container a2b train reads (native/dataset/ingest.h), with a report of the
// frames dropped and why.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "cli/io_guard.h"
#include "cli/output_folder.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "dataset/ingest.h"
#include "features/feature_set.h"
#include "train/dataset.h"

namespace a2b::cli {
namespace {

int run_dataset(const std::vector<std::string>& argv) {
  Args args(argv, {"--no-filter", "--quiet"},
            {"-o", "--output", "--reference", "--min-confidence", "--max-jump", "--min-segment", "--upsample",
             "--split", "--threads", "--fraction", "--features"});
  if (args.positional().empty()) throw InvalidInput("a2b dataset needs at least one take folder (or a folder of takes)");
  const std::string out = args.get("-o", args.get("--output"));
  if (out.empty()) throw InvalidInput("a2b dataset needs an output folder: -o DATASET");
  dataset::IngestOptions o;
  o.filter = !args.has("--no-filter");
  o.min_confidence = args.number("--min-confidence", 0.1, 0, 1);
  o.max_jump = args.number("--max-jump", 0.1, 0.001, 10);
  o.min_segment_seconds = args.number("--min-segment", 1.0, 0, 3600);
  o.upsample = static_cast<int>(args.number("--upsample", 4, 2, 4));
  o.threads = static_cast<int>(args.number("--threads", 1, 1, 256));
  o.features = args.get("--features", "mfcc28");
  features::named(o.features, "piano");  // an unknown name is refused before any take is read
  o.split = args.choice("--split", "", {"train", "test"});
  const double fraction = args.number("--fraction", 1, 0.01, 1);

  std::vector<std::string> takes;
  for (const std::string& in : args.positional())
    for (const std::string& t : dataset::take_folders(in)) takes.push_back(t);
  if (fraction < 1) {  // every other take, in name order, to the requested fraction
    std::vector<std::string> keep;
    for (size_t i = 0; i < takes.size(); ++i)
      if (std::floor((i + 1) * fraction) > std::floor(i * fraction)) keep.push_back(takes[i]);
    if (keep.empty())
      throw InvalidInput("option --fraction: " + args.get("--fraction") + " of " + std::to_string(takes.size()) +
                         " take(s) keeps none");
    takes = keep;
  }
  const std::string ref = args.get("--reference", takes.front());
  std::vector<std::string> inputs = args.positional();
  inputs.push_back(ref);
  check_outputs(inputs, {{"-o", out, Output::kFolder}});
  const auto reference = dataset::reference_pose(ref);

  dataset::IngestReport report;
  train::Dataset data = dataset::ingest(takes, reference, o, report);
  namespace fs = std::filesystem;
  std::error_code ec;
  OutputFolder folder(out);  // a failure while writing leaves no half dataset
  fs::create_directories(out, ec);
  if (!fs::is_directory(out)) throw InvalidInput(out + ": cannot create the dataset folder");
  train::write_dataset(out, data);
  AtomicFile rep((fs::path(out) / "ingest_report.json").string());
  rep.write(report.to_json() + "\n");
  rep.commit();
  folder.keep();
  if (!args.has("--quiet")) {
    std::fprintf(stderr, "a2b: dataset: %zu take(s), %lld frames, %lld kept (%.3f h), %zu sequences -> %s\n",
                 takes.size(), static_cast<long long>(report.frames), static_cast<long long>(report.kept),
                 report.hours_kept, data.sequences.size(), out.c_str());
    for (const auto& [reason, count] : report.dropped)
      std::fprintf(stderr, "a2b: dataset:   dropped %-15s %lld\n", reason.c_str(), static_cast<long long>(count));
  }
  return 0;
}

const Command dataset_command{
    "dataset",
    "TAKE... -o DATASET [--reference TAKE] [--no-filter] [--min-confidence X] [--max-jump F] [--min-segment S] "
    "[--upsample 4|2] [--split train|test] [--fraction F] [--threads N] [--features mfcc28|semitone|semitone-relative|mfcc28+semitone] [--quiet]",
    "OpenPose JSON takes (with their take.json sidecars and audio) -> the dataset a2b train reads: frame filtering, "
    "similarity alignment to a reference, 24 -> 96 Hz upsampling, features; writes ingest_report.json",
    &run_dataset};

}  // namespace
}  // namespace a2b::cli
