// a2b train: the training stage from the shell (native/train/trainer.h).
#include <cstdio>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "cli/io_guard.h"
#include "common/error.h"
#include "features/feature_set.h"
#include "train/checkpoint.h"
#include "train/dataset.h"
#include "train/trainer.h"

namespace a2b::cli {
namespace {

int run_train(const std::vector<std::string>& argv) {
  Args args(argv, {"--quiet", "--restart", "--bidirectional"},
            {"-o", "--output", "--instrument", "--hidden", "--seq-len", "--batch", "--lr", "--dropout", "--delay-ms",
             "--pca-k", "--pca-variance", "--seed", "--clip", "--patience", "--epochs", "--curve", "--val-fraction",
             "--features", "--velocity-weight", "--lr-schedule", "--ema-decay", "--validation"});
  if (args.positional().size() != 1)
    throw InvalidInput("a2b train takes one dataset folder, got " + std::to_string(args.positional().size()));
  train::TrainOptions o;
  o.output = args.get("-o", args.get("--output"));
  if (o.output.empty()) throw InvalidInput("a2b train needs an output model: -o MODEL.safetensors");
  o.instrument = args.choice("--instrument", "piano", {"piano", "violin"});
  o.features = args.get("--features");
  if (!o.features.empty()) features::named(o.features, o.instrument);  // an unknown name is refused first
  o.hidden = static_cast<int>(args.number("--hidden", 200, 1, 2048));
  o.seq_len = static_cast<int>(args.number("--seq-len", 60, 2, 10000));
  o.batch = static_cast<int>(args.number("--batch", 100, 1, 100000));
  o.lr = args.number("--lr", 0, 1e-7, 1);
  o.cosine_lr = args.choice("--lr-schedule", "constant", {"constant", "cosine"}) == "cosine";
  o.dropout = args.number("--dropout", -1, 0, 0.95);
  o.bidirectional = args.has("--bidirectional");
  o.velocity_weight = args.number("--velocity-weight", 0, 0, 1000);
  o.ema_decay = args.number("--ema-decay", 0, 0, 0.999999);
  o.validate_whole_pieces = args.choice("--validation", "pieces", {"pieces", "chunks"}) == "pieces";
  o.delay_ms = args.number("--delay-ms", -1, 0, 5000);  // -1: 24 ms causal, 0 bidirectional
  o.pca_k = static_cast<int>(args.number("--pca-k", 0, 1, 100));
  o.pca_variance = args.number("--pca-variance", 0.9, 0.01, 1);
  if (args.has("--pca-k") && args.has("--pca-variance"))
    throw InvalidInput("options --pca-k and --pca-variance exclude each other");
  o.seed = static_cast<uint64_t>(args.number("--seed", 1, 0, 1e15));
  o.clip = args.number("--clip", 5, 0, 1e9);
  o.patience = static_cast<int>(args.number("--patience", 10, 1, 1e6));
  o.max_epochs = static_cast<int>(args.number("--epochs", 200, 1, 1e6));
  o.val_fraction = args.number("--val-fraction", 0.2, 0.01, 0.9);
  std::string stem = o.output;
  if (stem.size() > 12 && stem.substr(stem.size() - 12) == ".safetensors") stem.resize(stem.size() - 12);
  o.curve = args.get("--curve", stem + ".curve");
  o.verbose = !args.has("--quiet");
  o.checkpoint = train::checkpoint_path_for(o.output);
  o.restart = args.has("--restart");
  o.command = "a2b train";
  for (const std::string& a : argv) o.command += " " + a;

  check_outputs({args.positional()[0]}, {{"-o", o.output},
                                         {"--curve", o.curve + ".csv"},
                                         {"--curve", o.curve + ".png"},
                                         {"-o", o.checkpoint}});
  const train::Dataset data = train::read_dataset(args.positional()[0]);
  const train::TrainResult r = train::train(data, o);
  std::fprintf(stderr, "a2b: train: best epoch %d, validation %.5f (%.2f px; constant-mean %.5f) -> %s, %s.csv, %s.png\n",
               r.best_epoch, r.best_val_loss, r.best_val_px, r.constant_val_loss, o.output.c_str(), o.curve.c_str(),
               o.curve.c_str());
  return 0;
}

const Command train_command{
    "train", "DATASET -o MODEL.safetensors [--instrument piano|violin] [--features mfcc28|semitone|semitone-relative|mfcc28+semitone|notes-by-hand] [--epochs N] [--patience N] [--pca-k K | "
             "--pca-variance F] [--hidden N] [--seq-len N] [--batch N] [--lr X] [--lr-schedule constant|cosine] [--dropout X] [--delay-ms X] "
             "[--bidirectional] [--velocity-weight X] [--ema-decay B] [--validation pieces|chunks] "
             "[--seed N] [--clip X] [--curve PREFIX] [--restart] [--quiet]",
    "trains the LSTM on a dataset folder (index.json + .npy pairs); writes the best-on-validation model and the "
    "loss curve (CSV, PNG); a checkpoint after every epoch (MODEL.checkpoint.safetensors) lets the same command "
    "resume a killed run, --restart ignores it; --bidirectional adds an LSTM over the reversed recording "
    "(look-ahead for bakes; delay 0 ms unless --delay-ms; the default causal LSTM is the one for streaming); "
    "--velocity-weight adds the error of the step-to-step change to the loss (0, the paper's, by default); "
    "--lr-schedule cosine lowers the learning rate from --lr toward 0 over --epochs (constant, the paper's, by default); "
    "--ema-decay B validates, keeps and writes a moving average of the weights over the optimiser's steps "
    "(B = 0.999 averages about 1000 steps; 0, off, by default); --validation pieces (the default) validates on "
    "whole pieces the run does not train on (a take's \"piece\"), chunks on a random fifth of all chunks (before "
    "session 15, and the shipped piano model's)",
    &run_train};

}  // namespace
}  // namespace a2b::cli
