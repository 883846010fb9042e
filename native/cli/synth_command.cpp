// a2b synth: a synthetic performance (native/synth) of a MIDI file or of a
// generated score, written as a take folder (synth/take.h): OpenPose JSON
// frames, the FluidSynth rendering, the score and the sidecar.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "cli/io_guard.h"
#include "cli/output_folder.h"
#include "common/error.h"
#include "synth/arrangement.h"
#include "synth/generator.h"
#include "synth/interpretation.h"
#include "synth/performer.h"
#include "synth/render.h"
#include "synth/score.h"
#include "synth/take.h"

namespace a2b::cli {
namespace {

int run_synth(const std::vector<std::string>& argv) {
  Args args(argv, {"--vary", "--camera", "--no-double-stops", "--interpret", "--quiet"},
            {"--instrument", "--out", "-o", "--score", "--generate", "--seed", "--track", "--channel", "--soundfont",
             "--program", "--jitter", "--missing-hands", "--wrong-person", "--extra-person", "--low-confidence",
             "--split", "--write-midi", "--lead", "--transpose", "--arrange"});
  if (!args.positional().empty()) throw InvalidInput("a2b synth takes no positional argument, got '" + args.positional()[0] + "'");
  const std::string out = args.get("--out", args.get("-o"));
  if (out.empty()) throw InvalidInput("a2b synth needs an output folder: --out DIR");
  const synth::Instrument instrument = synth::parse_instrument(args.get("--instrument", "piano"));
  const uint64_t seed = static_cast<uint64_t>(args.number("--seed", 1, 0, 1e15));
  if (args.has("--score") == args.has("--generate"))
    throw InvalidInput("a2b synth needs exactly one of --score PIECE.mid and --generate SECONDS");
  const std::string split = args.choice("--split", "train", {"train", "test"});

  synth::Score score;
  if (args.has("--score")) {
    synth::MidiOptions mo;
    mo.track = static_cast<int>(args.number("--track", 0, 1, 65535)) - 1;
    mo.channel = static_cast<int>(args.number("--channel", 0, 1, 16)) - 1;
    score = synth::read_midi(args.get("--score"), instrument, mo);
    if (args.has("--arrange")) {
      if (instrument != synth::Instrument::piano) throw InvalidInput("option --arrange plays a piano's left hand; the violin has one voice");
      score = synth::arranged(score, synth::parse_figure(args.choice("--arrange", "", synth::figure_names())));
    }
    const double semitones = args.number("--transpose", 0, -24, 24);
    if (semitones != std::floor(semitones))
      throw InvalidInput("option --transpose: " + args.get("--transpose") + " is not a whole number of semitones");
    score = synth::transposed(score, static_cast<int>(semitones));
  } else {
    if (args.has("--transpose")) throw InvalidInput("option --transpose moves a --score; a generated score has its own range");
    if (args.has("--arrange")) throw InvalidInput("option --arrange plays a --score's left hand; a generated score has its own textures");
    synth::GeneratorOptions go;
    go.instrument = instrument;
    go.seconds = args.number("--generate", 60, 1, 4 * 3600);
    go.seed = seed;
    go.double_stops = !args.has("--no-double-stops");
    score = synth::generate_score(go);
  }

  if (args.has("--interpret")) {  // its own generator: the room's variation stays what it was for a seed
    synth::Rng interpretation_rng(seed ^ 0x5EED1A7Eull);
    score = synth::interpret(score, synth::Interpretation::random(interpretation_rng));
  }

  synth::Rng rng(seed ^ 0xA5A5A5A5ull);
  synth::RenderOptions ro;
  const std::string soundfont = args.get("--soundfont", synth::kDefaultSoundfont);
  check_input_file("--soundfont", soundfont);
  if (args.has("--vary")) ro = synth::RenderOptions::random(rng, soundfont);
  ro.soundfont = soundfont;
  ro.program = static_cast<int>(args.number("--program", -1, 0, 127));

  synth::PerformerOptions po;
  po.seed = seed;
  po.camera_variation = args.has("--camera");
  synth::CorruptionOptions co;
  co.jitter_px = args.number("--jitter", 0, 0, 200);
  co.missing_hand_rate = args.number("--missing-hands", 0, 0, 1);
  co.wrong_person_rate = args.number("--wrong-person", 0, 0, 1);
  co.extra_person_rate = args.number("--extra-person", 0, 0, 1);
  co.low_confidence_rate = args.number("--low-confidence", 0, 0, 1);
  co.seed = seed + 17;

  synth::TakeOptions to;
  to.render = ro, to.performer = po, to.corruption = co, to.split = split;
  to.lead_seconds = args.number("--lead", 0, 0, 600);
  check_outputs({args.get("--score"), soundfont}, {{"--out", out, Output::kFolder}});
  OutputFolder folder(out);
  const synth::Performance perf = synth::write_take(out, score, to);
  folder.keep();
  size_t right = 0;
  for (const auto& n : score.notes) right += n.hand == synth::kRightHand;
  if (!args.has("--quiet"))
    std::fprintf(stderr, "a2b: synth: %s, %zu notes (%zu right hand), %.1f s, %zu frames -> %s\n",
                 synth::instrument_name(instrument), score.notes.size(), right, score.duration(), perf.frames.size(),
                 out.c_str());
  return 0;
}

const Command synth_command{
    "synth",
    "--instrument piano|violin --out DIR (--score PIECE.mid [--track N] [--channel N] [--transpose SEMITONES] "
    "[--arrange alberti|broken|stride|waltz|block] | "
    "--generate SECONDS) "
    "[--seed N] [--soundfont SF] [--program N] [--interpret] [--vary] [--camera] [--jitter PX] [--missing-hands F] "
    "[--wrong-person F] [--extra-person F] [--low-confidence F] [--lead SECONDS] [--split train|test] [--no-double-stops] "
    "[--quiet]",
    "a synthetic performance of a score: OpenPose JSON frames (24 fps, 1920x1080), FluidSynth audio (44.1 kHz), "
    "the score and a take.json sidecar; --interpret plays it at a random tempo, rubato, dynamics and articulation "
    "(staccato, legato); --transpose moves the score by semitones (-24..24, notes outside the instrument's range by "
    "octaves back into it); --arrange plays a piano score's left hand as that accompaniment figure over the "
    "score's own harmony; --lead adds silence (the room's sound) before and after, the performer at rest",
    &run_synth};

}  // namespace
}  // namespace a2b::cli
