#!/usr/bin/env bash
# Rebuilds the shipped models, models/piano.safetensors and models/violin.safetensors,
# from synthetic performances (DESIGN.md "The synthetic performer"), with fixed seeds.
# The defaults are the settings that won on real music (models/README.md):
# generated + real-score takes for both, piano MFCC-28 with a 200 ms delay, violin
# the semitone set; PIANO_FEATURES / PIANO_DELAY_MS / VIOLIN_FEATURES /
# VIOLIN_DELAY_MS choose others (the rows of scripts/ablations.sh):
#
#   scripts/build_models.sh            # needs a built a2b in build/ (or A2B_BUILD=DIR)
#
# A2B_MODELS=DIR writes the models there instead of models/ (to compare first);
# INSTRUMENTS="piano" rebuilds one.
#
# Per instrument, two kinds of takes:
# - GEN_PIECES generated pieces of GEN_SECONDS each (seeds 1.. for piano, 101..
#   for violin);
# - REAL_PIECES real compositions from the TRAIN side of the real-music split
#   (scripts/real_scores.py: the music21 corpus, the test side's composers and
#   collections never, and any piece sharing a long note sequence with a test
#   piece dropped), every one played RENDERS times, each time with another
#   interpretation (a2b synth --interpret: tempo, rubato, dynamics, staccato /
#   legato) and another soundfont.
# Takes rotate through four training soundfonts, FluidR3_GM, TimGM6mb, the
# csound GM bank and FluidR3Mono (MuseScore General is kept for the test set),
# with random recording variation (--vary: reverb, EQ, background noise of
# random colour, mains hum, applause, gain) and a random camera (--camera).
# Generated takes have a lead-in and lead-out of 2-6 s (--lead) in which only
# the room is heard and the performer waits at rest, so that the model learns
# that sound without music means no motion (paper Fig. 7). Every second
# generated take gets detector-like damage so the cleaning is exercised.
# Then `a2b dataset --features FEATURES` (aligned to a reference take filmed
# from the reference camera) and `a2b train` with the paper's hyperparameters
# (LSTM 200, 15 PCA coefficients, seq 60, batch 100, lr 1e-3 piano / 2e-3
# violin, dropout 0.1 / 0.15, seed 1) and the instrument's delay.
# 15 coefficients is the paper's count (its 90 % of the variance); on these
# synthetic performers 90 % is reached by 2 components (the hands' travel
# along the keyboard, the bow), which would leave out the fingers and the
# violinist's left hand. The trainings run side by side, one core each, under
# nice. Takes already written (take.json present) are kept, so a rerun resumes.
# Generated data (JSON and audio) stays in $A2B_WORK, out of git.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=${A2B_BUILD:-$ROOT/build}
WORK=${A2B_WORK:-$BUILD/models-data}
A2B=$BUILD/a2b
MODELS=${A2B_MODELS:-$ROOT/models}
INSTRUMENTS=${INSTRUMENTS:-piano violin}
GEN_PIECES=${GEN_PIECES:-12}
GEN_SECONDS=${GEN_SECONDS:-90}
REAL_PIECES=${REAL_PIECES:-24}
RENDERS=${RENDERS:-1}
# The winning setting per instrument (models/README.md).
PIANO_FEATURES=${PIANO_FEATURES:-mfcc28}
PIANO_DELAY_MS=${PIANO_DELAY_MS:-200}
VIOLIN_FEATURES=${VIOLIN_FEATURES:-semitone}
VIOLIN_DELAY_MS=${VIOLIN_DELAY_MS:-24}
EPOCHS=${EPOCHS:-30}
SF2=/usr/share/sounds/sf2
read -r -a TRAIN_SOUNDFONTS <<< "${SOUNDFONTS:-$SF2/FluidR3_GM.sf2 $SF2/TimGM6mb.sf2 $SF2/sf_GMbank.sf2 /usr/share/sounds/sf3/FluidR3Mono_GM.sf3}"
NSF=${#TRAIN_SOUNDFONTS[@]}
[ -x "$A2B" ] || { echo "build_models.sh: $A2B is missing: build first" >&2; exit 1; }
for sf in "${TRAIN_SOUNDFONTS[@]}"; do
  [ -f "$sf" ] || { echo "build_models.sh: $sf is missing: apt-get install fluid-soundfont-gm timgm6mb-soundfont csound-soundfont fluidr3mono-gm-soundfont" >&2; exit 1; }
done

make_generated() {  # instrument seed_base
  local inst=$1 base=$2 i dir damage
  mkdir -p "$WORK/$inst/takes"
  dir=$WORK/$inst/reference
  [ -f "$dir/take.json" ] || "$A2B" synth --instrument "$inst" --generate 30 --seed $((base + 999)) --out "$dir" --quiet
  for i in $(seq 1 "$GEN_PIECES"); do
    dir=$WORK/$inst/takes/$(printf %03d "$i")
    [ -f "$dir/take.json" ] && continue
    damage=()
    if ((i % 2 == 0)); then
      damage=(--jitter 1.5 --missing-hands 0.03 --wrong-person 0.01 --extra-person 0.03 --low-confidence 0.01)
    fi
    "$A2B" synth --instrument "$inst" --generate "$GEN_SECONDS" --seed $((base + i)) --lead $((2 + i % 5)) \
      --soundfont "${TRAIN_SOUNDFONTS[$((i % NSF))]}" --vary --camera "${damage[@]}" --out "$dir" --quiet
  done
}

make_real() {  # instrument seed_base
  local inst=$1 base=$2 scores=$WORK/$1/real-train mids n step i r dir
  ((REAL_PIECES > 0)) || return 0
  # The train side of the real-music split (the committed test side, docs/eval/<instrument>/scores, is checked against).
  [ -f "$scores/manifest.json" ] || /usr/bin/python3 scripts/real_scores.py --instrument "$inst" --split train --out "$scores"
  mapfile -t mids < <(ls "$scores"/*.mid | sort)
  n=${#mids[@]}
  step=$(( n > REAL_PIECES ? n / REAL_PIECES : 1 ))  # every step-th piece by name: all collections, evenly
  i=0
  for ((k = 0; k < n && i < REAL_PIECES; k += step)); do
    i=$((i + 1))
    for r in $(seq 1 "$RENDERS"); do
      dir=$WORK/$inst/takes/real_$(printf %03d "$i")_$r
      [ -f "$dir/take.json" ] && continue
      "$A2B" synth --instrument "$inst" --score "${mids[$k]}" --seed $((base + 1000 * r + i)) --interpret \
        --soundfont "${TRAIN_SOUNDFONTS[$(((i + r) % NSF))]}" --vary --camera --lead $((2 + (i + r) % 5)) --out "$dir" --quiet
    done
  done
}

make_dataset() {  # instrument features
  local inst=$1 f=$2
  [ -f "$WORK/$inst/dataset-$f/index.json" ] && return
  "$A2B" dataset "$WORK/$inst/takes" --reference "$WORK/$inst/reference" -o "$WORK/$inst/dataset-$f" \
    --features "$f" --threads 2 --quiet
}

train_model() {  # instrument features delay_ms
  local inst=$1 f=$2 ms=$3
  nice -n 10 "$A2B" train "$WORK/$inst/dataset-$f" -o "$MODELS/$inst.safetensors" --instrument "$inst" \
    --features "$f" --delay-ms "$ms" --epochs "$EPOCHS" --patience 10 --seed 1 --pca-k 15 \
    --curve "$MODELS/$inst.curve" --quiet
}

mkdir -p "$MODELS"
start=$(date +%s)
pids=()
for inst in $INSTRUMENTS; do
  base=$([ "$inst" = violin ] && echo 100 || echo 0)
  make_generated "$inst" "$base"
  make_real "$inst" "$base"
  if [ "$inst" = violin ]; then f=$VIOLIN_FEATURES ms=$VIOLIN_DELAY_MS; else f=$PIANO_FEATURES ms=$PIANO_DELAY_MS; fi
  make_dataset "$inst" "$f"
  echo "== $inst data ready after $(( $(date +%s) - start )) s"
  train_model "$inst" "$f" "$ms" > "$WORK/$inst.train.log" 2>&1 &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p"; done
for inst in $INSTRUMENTS; do tail -n 1 "$WORK/$inst.train.log"; done
echo "== models rebuilt in $(( $(date +%s) - start )) s"
