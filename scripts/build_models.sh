#!/usr/bin/env bash
# Rebuilds the shipped models, models/piano.safetensors and models/violin.safetensors,
# from synthetic performances (DESIGN.md "The synthetic performer"), with fixed seeds.
# The defaults are the settings that won on real music (models/README.md):
# generated + real-score pieces (96 for the piano, 48 for the violin), each
# played twice (RENDERS=2); piano MFCC-28, causal LSTM with a 400 ms delay and
# the velocity term in its loss (weight 10), trained on chunks of 800 steps
# (8.3 s) in batches of 8, 60 epochs at most;
# violin the semitone set, bidirectional LSTM, a moving average of its weights
# (β 0.998), validated on whole pieces.
# The piano model is a pair (PIANO_PAIR=1, session 18; model/model.h "A
# pair"): the MFCC-28 network above and a second one of the same setting
# trained on the takes' notes by hand (scripts/feature_probe.py hands), which
# hears them at bake through key templates learnt from the training takes
# (scripts/nmf_probe.py learn, about 15 min); `a2b model pair` writes both in
# models/piano.safetensors, whose keypoints are their mean. The members and the
# templates stay in $A2B_WORK/piano/pair/. PIANO_PAIR=0: the MFCC-28 model alone.
# PIANO_FEATURES / PIANO_DELAY_MS / PIANO_NETWORK / PIANO_VELOCITY_WEIGHT and the VIOLIN_ ones,
# REAL_PIECES and RENDERS choose others (the rows of scripts/ablations.sh):
#
#   scripts/build_models.sh            # needs a built a2b in build/ (or A2B_BUILD=DIR)
#
# A2B_MODELS=DIR writes the models there instead of models/ (to compare first);
# INSTRUMENTS="piano" rebuilds one; DATA_ONLY=1 makes the takes and datasets
# and stops before training (for scripts/ablations.sh).
#
# Per instrument, two kinds of takes:
# - GEN_PIECES generated pieces of GEN_SECONDS each (seeds 1.. for piano, 101..
#   for violin);
# - REAL_PIECES real compositions from the TRAIN side of the real-music split
#   (scripts/real_scores.py: the music21 corpus, the test side's composers and
#   collections never, and any piece sharing a long note sequence with a test
#   piece dropped), every one played RENDERS times, each time with another
#   interpretation (a2b synth --interpret: tempo, rubato, dynamics, staccato /
#   legato, slurs) and another soundfont.
# Takes rotate through four training soundfonts, FluidR3_GM, TimGM6mb, the
# csound GM bank and FluidR3Mono (MuseScore General is kept for the test set),
# with random recording variation (--vary: reverb, EQ, background noise of
# random colour, mains hum, applause, gain) and a random camera (--camera).
# All takes have a lead-in and lead-out of 2-6 s (--lead) in which only
# the room is heard and the performer waits at rest, so that the model learns
# that sound without music means no motion (paper Fig. 7). Every second
# generated take gets detector-like damage so the cleaning is exercised.
# Then `a2b dataset --features FEATURES` (aligned to a reference take filmed
# from the reference camera) and `a2b train` with the paper's hyperparameters
# (LSTM 200, 15 PCA coefficients, seq 60, batch 100, lr 1e-3 piano / 2e-3
# violin, dropout 0.1 / 0.15, seed 1) and the instrument's delay; the piano's
# chunks are 800 steps in batches of 8 (about the 6000 steps a batch of 100 x 60
# has): with its 38-step delay, chunks of 60 left 22 steps of loss and 0.6 s of
# context (models/README.md, sessions 9 and 10).
# 15 coefficients is the paper's count (its 90 % of the variance); on these
# synthetic performers 90 % is reached by 2 components (the hands' travel
# along the keyboard, the bow), which would leave out the fingers and the
# violinist's left hand. The trainings run side by side, one core each, under
# nice. Takes already written (take.json present) are kept, so a rerun resumes.
# Generated data (JSON and audio) stays in $A2B_WORK, out of git.
set -euo pipefail
cd "$(dirname "$0")/.."
# Relative to the checkout by default, so the models' metadata (the training
# command) names no machine's folders.
BUILD=${A2B_BUILD:-build}
WORK=${A2B_WORK:-$BUILD/models-data}
A2B=$BUILD/a2b
MODELS=${A2B_MODELS:-models}
INSTRUMENTS=${INSTRUMENTS:-piano violin}
GEN_PIECES=${GEN_PIECES:-12}
GEN_SECONDS=${GEN_SECONDS:-90}
# Real pieces per instrument (REAL_PIECES sets both): the piano learns more
# from 96 (models/README.md, session 8), the violin did not (session 6).
PIANO_REAL_PIECES=${REAL_PIECES:-${PIANO_REAL_PIECES:-96}}
VIOLIN_REAL_PIECES=${REAL_PIECES:-${VIOLIN_REAL_PIECES:-48}}
RENDERS=${RENDERS:-2}
# Transposed renders (1) or not (0): every render of a real piece after the
# first is moved by t = (7k + 5r) mod 19 - 7 semitones (piece k, render r),
# -7..+11, spread evenly over the pieces (a2b synth --transpose). Why: the
# training pieces' right hand plays lower than real piano music does (its
# 95th percentile is F5 in the music21 training scores, E6 in the test
# pieces), so the hands and the sound of the upper keyboard are rare in them.
PIANO_TRANSPOSE=${PIANO_TRANSPOSE:-0}
VIOLIN_TRANSPOSE=${VIOLIN_TRANSPOSE:-0}
# Arranged renders (1) or not (0), piano only: the last render of a real piece
# (of two or more) plays the piece's left hand as an accompaniment figure over
# its harmony (a2b synth --arrange; piece k: alberti, broken, stride, waltz,
# block for k mod 5). Why: the training scores are chorales, motets and
# quartets, whose lower voices move a step at a time, and real piano music's
# left hand leaps and arpeggiates (synth/arrangement.h).
PIANO_ARRANGE=${PIANO_ARRANGE:-0}
FIGURES=(alberti broken stride waltz block)
# The winning setting per instrument (models/README.md).
PIANO_FEATURES=${PIANO_FEATURES:-mfcc28}
PIANO_PAIR=${PIANO_PAIR:-1}
PIANO_DELAY_MS=${PIANO_DELAY_MS:-400}
VIOLIN_FEATURES=${VIOLIN_FEATURES:-semitone}
VIOLIN_DELAY_MS=${VIOLIN_DELAY_MS:-24}
# lstm (causal: hears DELAY_MS ahead, for streaming) or bilstm (the whole
# recording, both directions: a bake's look-ahead; DELAY_MS is then ignored).
PIANO_NETWORK=${PIANO_NETWORK:-lstm}
VIOLIN_NETWORK=${VIOLIN_NETWORK:-bilstm}
# λ of the loss's velocity term (a2b train --velocity-weight; 0 = the paper's loss).
PIANO_VELOCITY_WEIGHT=${PIANO_VELOCITY_WEIGHT:-10}
VIOLIN_VELOCITY_WEIGHT=${VIOLIN_VELOCITY_WEIGHT:-0}
# β of the moving average of the weights that is validated and kept (a2b
# train --ema-decay; 0 = off, the optimiser's own weights).
PIANO_EMA_DECAY=${PIANO_EMA_DECAY:-0}
VIOLIN_EMA_DECAY=${VIOLIN_EMA_DECAY:-0.998}
# What validates (a2b train --validation): whole pieces the run does not train
# on, or a random fifth of all chunks. The piano keeps chunks: validated on whole
# pieces (about a fifth of its 108), seed 1 kept epoch 25, unbeaten in the 35 after it,
# and on real music two seeds scored 0.85x and 0.79x against chunks' 0.77x and
# 0.76x (models/README.md, session 15). Whole pieces need a dataset made by
# a2b dataset since session 15 (it records each take's piece).
PIANO_VALIDATION=${PIANO_VALIDATION:-chunks}
VIOLIN_VALIDATION=${VIOLIN_VALIDATION:-pieces}
# Training chunks: steps per chunk (truncated BPTT) and chunks per batch.
PIANO_SEQ_LEN=${PIANO_SEQ_LEN:-800}
PIANO_BATCH=${PIANO_BATCH:-8}
VIOLIN_SEQ_LEN=${VIOLIN_SEQ_LEN:-60}
VIOLIN_BATCH=${VIOLIN_BATCH:-100}
# Epochs at most, and the patience: epochs without a better validation loss
# before training stops. EPOCHS sets both instruments' epochs (ablations.sh).
PIANO_EPOCHS=${EPOCHS:-${PIANO_EPOCHS:-60}}
VIOLIN_EPOCHS=${EPOCHS:-${VIOLIN_EPOCHS:-30}}
PIANO_PATIENCE=${PIANO_PATIENCE:-10}
VIOLIN_PATIENCE=${VIOLIN_PATIENCE:-10}
# Dropout on the LSTM's output (the paper's 0.1 piano, 0.15 violin).
PIANO_DROPOUT=${PIANO_DROPOUT:-0.1}
VIOLIN_DROPOUT=${VIOLIN_DROPOUT:-0.15}
# constant (the paper's) or cosine (a2b train --lr-schedule).
PIANO_LR_SCHEDULE=${PIANO_LR_SCHEDULE:-constant}
VIOLIN_LR_SCHEDULE=${VIOLIN_LR_SCHEDULE:-constant}
# The training's seed (split, initialisation, batch order, dropout): another
# seed measures how far two trainings of one setting differ.
SEED=${SEED:-1}
SF2=/usr/share/sounds/sf2
read -r -a TRAIN_SOUNDFONTS <<< "${SOUNDFONTS:-$SF2/FluidR3_GM.sf2 $SF2/TimGM6mb.sf2 $SF2/sf_GMbank.sf2 /usr/share/sounds/sf3/FluidR3Mono_GM.sf3}"
NSF=${#TRAIN_SOUNDFONTS[@]}
[ -x "$A2B" ] || { echo "build_models.sh: $A2B is missing: build first" >&2; exit 1; }
for sf in "${TRAIN_SOUNDFONTS[@]}"; do
  [ -f "$sf" ] || { echo "build_models.sh: $sf is missing: apt-get install fluid-soundfont-gm timgm6mb-soundfont csound-soundfont fluidr3mono-gm-soundfont" >&2; exit 1; }
done

dataset_name() {  # features
  local changed=""
  if ((TRANSPOSE)); then changed+=t; fi
  if ((ARRANGE)); then changed+=a; fi
  echo "dataset-$1-real${REAL_PIECES}x$RENDERS$changed"
}

make_generated() {  # instrument seed_base
  local inst=$1 base=$2 i dir damage
  mkdir -p "$WORK/$inst/takes"
  dir=$WORK/$inst/reference
  [ -f "$dir/take.json" ] || "$A2B" synth --instrument "$inst" --generate 30 --seed $((base + 999)) --out "$dir" --quiet
  for i in $(seq 1 "$GEN_PIECES"); do
    dir=$WORK/$inst/takes/$(printf %03d "$i")
    damage=()
    if ((i % 2 == 0)); then
      damage=(--jitter 1.5 --missing-hands 0.03 --wrong-person 0.01 --extra-person 0.03 --low-confidence 0.01)
    fi
    takes+=("$dir")
    [ -f "$dir/take.json" ] && continue
    "$A2B" synth --instrument "$inst" --generate "$GEN_SECONDS" --seed $((base + i)) --lead $((2 + i % 5)) \
      --soundfont "${TRAIN_SOUNDFONTS[$((i % NSF))]}" --vary --camera "${damage[@]}" --out "$dir" --quiet
  done
}

make_real() {  # instrument seed_base
  local inst=$1 base=$2 scores=$WORK/$1/real-train mids n j k r dir arrange
  ((REAL_PIECES > 0)) || return 0
  # The train side of the real-music split (the committed test side, docs/eval/<instrument>/scores, is checked against).
  [ -f "$scores/manifest.json" ] || /usr/bin/python3 scripts/real_scores.py --instrument "$inst" --split train --out "$scores"
  mapfile -t mids < <(ls "$scores"/*.mid | sort)
  # Pieces of one part have no left hand to arrange (the manifest says "left: parts none").
  local one_part
  one_part=$(/usr/bin/python3 -c 'import json, sys
print(" ".join(p["file"] for p in json.load(open(sys.argv[1]))["pieces"] if p["part"].endswith("left: parts none")))' \
    "$scores/manifest.json")
  n=${#mids[@]}
  # Pieces k = j n / REAL_PIECES by name: all collections, evenly, and the
  # pieces of a smaller REAL_PIECES among those of a larger one (a take is named
  # by its piece and seeded by k, so it is the same take in both).
  for ((j = 0; j < REAL_PIECES && j < n; j++)); do
    k=$((j * n / (REAL_PIECES < n ? REAL_PIECES : n)))
    for r in $(seq 1 "$RENDERS"); do
      t=0 arrange=() dir=$WORK/$inst/takes/real_$(basename "${mids[$k]}" .mid)_$r
      if ((TRANSPOSE && r > 1)); then t=$(((7 * k + 5 * r) % 19 - 7)); fi
      if ((t != 0)); then dir+=_t$t; fi
      if ((ARRANGE && r > 1 && r == RENDERS)) && [[ " $one_part " != *" $(basename "${mids[$k]}") "* ]]; then
        arrange=(--arrange "${FIGURES[$((k % 5))]}")
        dir+=_${FIGURES[$((k % 5))]}
      fi
      takes+=("$dir")
      [ -f "$dir/take.json" ] && continue
      "$A2B" synth --instrument "$inst" --score "${mids[$k]}" --transpose "$t" "${arrange[@]}" --seed $((base + 1000 * r + k)) --interpret \
        --soundfont "${TRAIN_SOUNDFONTS[$(((k + r) % NSF))]}" --vary --camera --lead $((2 + (k + r) % 5)) --out "$dir" --quiet
    done
  done
}

# The dataset of exactly the takes chosen above (the folder may hold more, of other settings).
make_dataset() {  # instrument features
  local inst=$1 f=$2 out=$WORK/$1/$(dataset_name "$2")
  [ -f "$out/index.json" ] && return
  "$A2B" dataset "${takes[@]}" --reference "$WORK/$inst/reference" -o "$out" --features "$f" --threads 2 --quiet
}

train_model() {  # instrument features dataset output curve delay_ms network epochs velocity_weight seq_len batch patience lr_schedule dropout ema_decay validation
  local inst=$1 f=$2 data=$3 out=$4 curve=$5
  shift 5
  local look=(--delay-ms "$1") velocity=() average=()
  [ "$2" = bilstm ] && look=(--bidirectional)
  [ "$4" != 0 ] && velocity=(--velocity-weight "$4")
  [ "${10}" != 0 ] && average=(--ema-decay "${10}")
  nice -n 10 "$A2B" train "$data" -o "$out" --instrument "$inst" \
    --features "$f" "${look[@]}" "${velocity[@]}" "${average[@]}" --epochs "$3" --seq-len "$5" --batch "$6" --patience "$7" \
    --lr-schedule "$8" --dropout "$9" --validation "${11}" --seed "$SEED" --pca-k 15 \
    --curve "$curve" --quiet
}

mkdir -p "$MODELS"
start=$(date +%s)
pids=() logs=()
for inst in $INSTRUMENTS; do
  base=$([ "$inst" = violin ] && echo 100 || echo 0)
  REAL_PIECES=$([ "$inst" = violin ] && echo "$VIOLIN_REAL_PIECES" || echo "$PIANO_REAL_PIECES")  # read by make_real, dataset_name
  TRANSPOSE=$([ "$inst" = violin ] && echo "$VIOLIN_TRANSPOSE" || echo "$PIANO_TRANSPOSE")
  ARRANGE=$([ "$inst" = violin ] && echo 0 || echo "$PIANO_ARRANGE")
  takes=()
  make_generated "$inst" "$base"
  make_real "$inst" "$base"
  if [ "$inst" = violin ]; then
    f=$VIOLIN_FEATURES ms=$VIOLIN_DELAY_MS net=$VIOLIN_NETWORK epochs=$VIOLIN_EPOCHS vw=$VIOLIN_VELOCITY_WEIGHT seq_len=$VIOLIN_SEQ_LEN batch=$VIOLIN_BATCH
    patience=$VIOLIN_PATIENCE schedule=$VIOLIN_LR_SCHEDULE dropout=$VIOLIN_DROPOUT ema=$VIOLIN_EMA_DECAY validation=$VIOLIN_VALIDATION
  else
    f=$PIANO_FEATURES ms=$PIANO_DELAY_MS net=$PIANO_NETWORK epochs=$PIANO_EPOCHS vw=$PIANO_VELOCITY_WEIGHT seq_len=$PIANO_SEQ_LEN batch=$PIANO_BATCH
    patience=$PIANO_PATIENCE schedule=$PIANO_LR_SCHEDULE dropout=$PIANO_DROPOUT ema=$PIANO_EMA_DECAY validation=$PIANO_VALIDATION
  fi
  make_dataset "$inst" "$f"
  pair=$([ "$inst" = piano ] && echo "$PIANO_PAIR" || echo 0)
  if ((pair)); then
    # The notes member's data: the semitone set of the same takes, and a copy holding their scores' notes by hand.
    make_dataset "$inst" semitone
    tones=$WORK/$inst/$(dataset_name semitone) pairs=$WORK/$inst/pair
    mkdir -p "$pairs"
    [ -f "$pairs/notes-by-hand/index.json" ] ||
      A2B=$A2B /usr/bin/python3 scripts/feature_probe.py hands "$tones" "$pairs/notes-by-hand"
  fi
  echo "== $inst data ready after $(( $(date +%s) - start )) s"
  [ -n "${DATA_ONLY:-}" ] && continue
  setting=("$ms" "$net" "$epochs" "$vw" "$seq_len" "$batch" "$patience" "$schedule" "$dropout" "$ema" "$validation")
  logs+=("$WORK/$inst.train.${MODELS//\//_}.log")  # one per output folder: rows may train side by side
  if ((pair)); then
    train_model "$inst" "$f" "$WORK/$inst/$(dataset_name "$f")" "$pairs/mfcc.safetensors" "$MODELS/$inst.curve" \
      "${setting[@]}" > "${logs[-1]}" 2>&1 &
    pids+=($!)
    logs+=("$WORK/$inst.notes.train.${MODELS//\//_}.log")
    train_model "$inst" notes-by-hand "$pairs/notes-by-hand" "$pairs/notes.safetensors" "$MODELS/$inst.notes.curve" \
      "${setting[@]}" > "${logs[-1]}" 2>&1 &
    pids+=($!)
    [ -f "$pairs/key-templates.npy" ] || A2B=$A2B nice -n 10 /usr/bin/python3 scripts/nmf_probe.py learn "$tones" "$pairs/key-templates.npy"
    for p in "${pids[@]: -2}"; do wait "$p"; done
    "$A2B" model pair "$pairs/mfcc.safetensors" "$pairs/notes.safetensors" --key-templates "$pairs/key-templates.npy" \
      -o "$MODELS/$inst.safetensors"
  else
    train_model "$inst" "$f" "$WORK/$inst/$(dataset_name "$f")" "$MODELS/$inst.safetensors" "$MODELS/$inst.curve" \
      "${setting[@]}" > "${logs[-1]}" 2>&1 &
    pids+=($!)
  fi
done
for p in "${pids[@]}"; do wait "$p"; done
[ -n "${DATA_ONLY:-}" ] && exit 0
for log in "${logs[@]}"; do tail -n 1 "$log"; done
echo "== models rebuilt in $(( $(date +%s) - start )) s"
