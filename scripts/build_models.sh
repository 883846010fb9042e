#!/usr/bin/env bash
# Rebuilds the shipped models, models/piano.safetensors and models/violin.safetensors,
# from synthetic performances (DESIGN.md "The synthetic performer"), with fixed seeds:
#
#   scripts/build_models.sh            # needs a built a2b in build/ (or A2B_BUILD=DIR)
#
# A2B_MODELS=DIR writes the models there instead of models/ (to compare first).
#
# Per instrument: PIECES generated pieces of SECONDS each (seeds 1.. for piano,
# 101.. for violin), rendered alternately with FluidR3_GM and TimGM6mb
# (MuseScore General is kept out of training for the held-out check), random
# recording variation (--vary: reverb, EQ, background noise of random colour,
# mains hum, applause, gain) and a random camera (--camera); each take has a
# lead-in and lead-out of 2-6 s (--lead) in which only the room is heard and
# the performer waits at rest, so that the model learns that sound without
# music means no motion (paper Fig. 7). Every second take gets detector-like
# damage so the cleaning is exercised. Then `a2b dataset` (aligned to a
# reference take filmed from the reference camera) and `a2b train` with the
# paper's hyperparameters (LSTM 200, 15 PCA coefficients, seq 60, batch 100,
# lr 1e-3 piano / 2e-3 violin, dropout 0.1 / 0.15, delay 24 ms, seed 1).
# 15 coefficients is the paper's count (its 90 % of the variance); on these
# synthetic performers 90 % is reached by 2 components (the hands' travel
# along the keyboard, the bow), which would leave out the fingers and the
# violinist's left hand. The two trainings run side by side, one core each,
# under nice.
# Takes already written (take.json present) are kept, so a rerun resumes.
# Generated data (about 2 GB of JSON and audio) stays in $A2B_WORK, out of git.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=${A2B_BUILD:-$ROOT/build}
WORK=${A2B_WORK:-$BUILD/models-data}
A2B=$BUILD/a2b
MODELS=${A2B_MODELS:-$ROOT/models}
PIECES=${PIECES:-33}
SECONDS_PER=${SECONDS_PER:-120}
EPOCHS=${EPOCHS:-30}
SF2=/usr/share/sounds/sf2
TRAIN_SOUNDFONTS=("$SF2/FluidR3_GM.sf2" "$SF2/TimGM6mb.sf2")
[ -x "$A2B" ] || { echo "build_models.sh: $A2B is missing: build first" >&2; exit 1; }
for sf in "${TRAIN_SOUNDFONTS[@]}"; do
  [ -f "$sf" ] || { echo "build_models.sh: $sf is missing: apt-get install fluid-soundfont-gm timgm6mb-soundfont" >&2; exit 1; }
done

make_data() {  # instrument seed_base
  local inst=$1 base=$2 i dir damage
  mkdir -p "$WORK/$inst/takes"
  dir=$WORK/$inst/reference
  [ -f "$dir/take.json" ] || "$A2B" synth --instrument "$inst" --generate 30 --seed $((base + 999)) --out "$dir" --quiet
  for i in $(seq 1 "$PIECES"); do
    dir=$WORK/$inst/takes/$(printf %03d "$i")
    [ -f "$dir/take.json" ] && continue
    damage=()
    if ((i % 2 == 0)); then
      damage=(--jitter 1.5 --missing-hands 0.03 --wrong-person 0.01 --extra-person 0.03 --low-confidence 0.01)
    fi
    "$A2B" synth --instrument "$inst" --generate "$SECONDS_PER" --seed $((base + i)) --lead $((2 + i % 5)) \
      --soundfont "${TRAIN_SOUNDFONTS[$((i % 2))]}" --vary --camera "${damage[@]}" --out "$dir" --quiet
  done
  "$A2B" dataset "$WORK/$inst/takes" --reference "$WORK/$inst/reference" -o "$WORK/$inst/dataset" --threads 2
}

train_model() {  # instrument
  local inst=$1
  nice -n 10 "$A2B" train "$WORK/$inst/dataset" -o "$MODELS/$inst.safetensors" --instrument "$inst" \
    --epochs "$EPOCHS" --patience 10 --seed 1 --pca-k 15 --curve "$MODELS/$inst.curve" --quiet
}

mkdir -p "$MODELS"
start=$(date +%s)
make_data piano 0
make_data violin 100
echo "== data ready after $(( $(date +%s) - start )) s"
train_model piano > "$WORK/piano.train.log" 2>&1 &
p1=$!
train_model violin > "$WORK/violin.train.log" 2>&1 &
p2=$!
wait $p1
wait $p2
tail -n 1 "$WORK/piano.train.log" "$WORK/violin.train.log"
echo "== models rebuilt in $(( $(date +%s) - start )) s"
