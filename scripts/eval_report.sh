#!/usr/bin/env bash
# Regenerates the evaluation reports docs/eval/piano/report.md and
# docs/eval/violin/report.md (tables, PNG plots, skeleton video) from the
# shipped models:
#
#   scripts/eval_report.sh       # after scripts/build_models.sh; A2B_BUILD, A2B_WORK as there
#
# A2B_MODELS=DIR evaluates the models there instead of models/, and
# A2B_REPORTS=DIR writes the reports there instead of docs/eval (to compare
# before replacing what is committed).
#
# The variants of scripts/ablations.sh that have been trained (in
# $A2B_WORK/<instrument>/ablations) are reported as further rows of the table.
#
# Held-out pieces per instrument (never in training): the hand-written
# examples/<instrument>_phrase.mid rendered with MuseScore General (a soundfont
# kept out of training), three generated pieces (seeds 9001-9003, 60 s, FluidR3
# with random recording variation and camera) and one generated piece with
# MuseScore General. All are aligned to the same reference take as training,
# and hold music only (no lead-in or lead-out of silence, which would flatter
# the error).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=${A2B_BUILD:-$ROOT/build}
WORK=${A2B_WORK:-$BUILD/models-data}
A2B=$BUILD/a2b
MODELS=${A2B_MODELS:-models}
REPORTS=${A2B_REPORTS:-docs/eval}
HELD_OUT_SF=/usr/share/sounds/sf3/MuseScore_General.sf3
FLUID=/usr/share/sounds/sf2/FluidR3_GM.sf2
[ -f "$HELD_OUT_SF" ] || { echo "eval_report.sh: $HELD_OUT_SF is missing: apt-get install musescore-general-soundfont" >&2; exit 1; }
for inst in piano violin; do
  T=$WORK/$inst/test-takes
  mkdir -p "$T"
  [ -f "$T/a_handwritten/take.json" ] || "$A2B" synth --instrument "$inst" --score "examples/${inst}_phrase.mid" \
    --soundfont "$HELD_OUT_SF" --split test --out "$T/a_handwritten" --quiet
  for seed in 9001 9002 9003; do
    [ -f "$T/generated_$seed/take.json" ] || "$A2B" synth --instrument "$inst" --generate 60 --seed "$seed" \
      --soundfont "$FLUID" --vary --camera --split test --out "$T/generated_$seed" --quiet
  done
  [ -f "$T/musescore_9004/take.json" ] || "$A2B" synth --instrument "$inst" --generate 60 --seed 9004 \
    --soundfont "$HELD_OUT_SF" --vary --camera --split test --out "$T/musescore_9004" --quiet
  "$A2B" dataset "$T" --reference "$WORK/$inst/reference" --split test -o "$WORK/$inst/test" --quiet
  mkdir -p "$REPORTS/$inst"
  rows=("final=$MODELS/$inst.safetensors")
  for name in final_same_budget frames_not_dropped half_data pca_5 pca_30 dropout_0 dropout_0.6 seq_200 no_delay upsampling_2x; do
    model=$WORK/$inst/ablations/$name.safetensors
    [ -f "$model" ] && rows+=("${name//_/ }=$model")
  done
  note="Pieces: a_handwritten = examples/${inst}_phrase.mid (hand-written, MuseScore General, a soundfont not in training); generated_9001-9003 = generator, FluidR3 with recording variation; musescore_9004 = generator, MuseScore General. Model: models/$inst.safetensors (scripts/build_models.sh)."
  if ((${#rows[@]} > 1)); then
    budget="with the final model's seed and epoch budget"
    [ -f "$WORK/$inst/ablations/final_same_budget.safetensors" ] &&
      budget="with the final model's seed within a smaller epoch budget; final same budget = the final model's settings trained within that budget"
    note+=" The other rows are the variants of the paper's Tables 1-2, each changing one setting of the final model (scripts/ablations.sh, ${budget}; data: dataset-no-filter = frames not dropped, dataset-half = every second training take, dataset-upsample-2 = keypoints upsampled 2x, 24 -> 48 Hz)."
  fi
  # Relative to the checkout when it is inside it: the report names this path.
  "$A2B" eval --test "${WORK#"$ROOT"/}/$inst/test" --out "$REPORTS/$inst" --title "a2b $inst: held-out evaluation" \
    --video-audio "$T/a_handwritten/audio.wav" --note "$note" "${rows[@]}"
done
# a2b writes PNGs with stored (uncompressed) zlib blocks; deflate them for git.
for png in "$REPORTS"/*/*.png "$MODELS"/*.curve.png; do
  ffmpeg -y -loglevel error -i "$png" -compression_level 9 "$png.tmp.png" && mv "$png.tmp.png" "$png"
done
