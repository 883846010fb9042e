#!/usr/bin/env bash
# Trains the variants of the paper's Tables 1-2 for both instruments, each
# changing one thing of the final model (scripts/build_models.sh), same seed:
#
#   scripts/ablations.sh          # after scripts/build_models.sh; A2B_BUILD, A2B_WORK as there
#   scripts/eval_report.sh        # then reports each variant as a row beside the baselines
#
#   frames_not_dropped  dataset without the frame filtering (a2b dataset --no-filter)
#   half_data           50 % of the training takes (a2b dataset --fraction 0.5)
#   pca_5, pca_30       5 or 30 PCA coefficients instead of 15
#   dropout_0, dropout_0.6
#   seq_200             training chunks of 200 steps instead of 60
#   no_delay            0 ms instead of 24 ms
#   upsampling_2x       keypoints upsampled 2x (24 -> 48 Hz, each pose held two
#                       96 Hz steps) instead of 4x (24 -> 96 Hz)
#
# and the rows of issue 13 (features x look-ahead x data), each a full
# training of its own:
#   <features>_generated          generated takes only (today's data), delay 24 ms
#   <features>_real               generated + real-score takes, delay 24 ms
#   <features>_real_delay_<ms>    generated + real-score takes, delay 100 / 200 / 300 ms
# for <features> = mfcc28 and semitone. A model is evaluated on a test dataset
# of its own feature set (a2b dataset --features, a2b eval).
#
# and the second round of issue 13 (real-score takes with slurs and the
# generated takes' 2-6 s lead-in and lead-out): each row is
# scripts/build_models.sh itself for one instrument, with the settings below
# (one change from the row before it or from the shipped model), its model in
# $A2B_WORK/rows/<name>/<instrument>.safetensors:
#   <instrument>_real48[x2]_<network>   48 real-score pieces (x2: each played
#                                       twice, RENDERS=2), causal LSTM with the
#                                       delay given or bidirectional (bilstm)
# ROUND2_ONLY=1 trains only these (the earlier rows' takes were another set).
#
# Models go to $A2B_WORK/<instrument>/ablations/<name>.safetensors (out of git);
# a finished one is kept, so a rerun resumes. ABLATION_EPOCHS (default 30) and
# ABLATION_PATIENCE (default 10) are the final model's unless set lower to
# save time; then the final model's settings are trained again within that
# budget too (final_same_budget), so that each variant has a fair reference.
# The report's "trained with" column shows each model's best epoch.
# Piano and violin train side by side, one core each, under nice.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=${A2B_BUILD:-$ROOT/build}
WORK=${A2B_WORK:-$BUILD/models-data}
A2B=$BUILD/a2b
FEATURES=${FEATURES:-mfcc28}  # the set of the paper's variants below (frames_not_dropped … upsampling_2x)
EPOCHS=${ABLATION_EPOCHS:-30}
PATIENCE=${ABLATION_PATIENCE:-10}
[ -x "$A2B" ] || { echo "ablations.sh: $A2B is missing: build first" >&2; exit 1; }
for inst in piano violin; do
  [ -d "$WORK/$inst/takes" ] || { echo "ablations.sh: $WORK/$inst/takes is missing: run scripts/build_models.sh first" >&2; exit 1; }
done

dataset_variant() {  # instrument name features options...
  local inst=$1 name=$2 f=$3
  shift 3
  [ -f "$WORK/$inst/$name/index.json" ] && return
  "$A2B" dataset "$WORK/$inst/takes" --reference "$WORK/$inst/reference" -o "$WORK/$inst/$name" --threads 2 --quiet \
    --features "$f" "$@"
}

generated_only() {  # instrument features: the generated takes (001, 002, ...) alone
  local inst=$1 f=$2
  [ -f "$WORK/$inst/generated-$f/index.json" ] && return
  "$A2B" dataset "$WORK/$inst"/takes/[0-9]* --reference "$WORK/$inst/reference" -o "$WORK/$inst/generated-$f" \
    --threads 2 --quiet --features "$f"
}

train_variant() {  # instrument name dataset options...
  local inst=$1 name=$2 data=$3 dir=$WORK/$1/ablations
  shift 3
  [ -f "$dir/$name.safetensors" ] && return
  mkdir -p "$dir"
  # Written under a temporary name: a2b train saves every better epoch, so a
  # file with the final name is a finished training.
  nice -n 10 "$A2B" train "$WORK/$inst/$data" -o "$dir/$name.partial.safetensors" --instrument "$inst" \
    --epochs "$EPOCHS" --patience "$PATIENCE" --seed 1 --curve "$dir/$name.curve" --quiet "$@" > "$dir/$name.log" 2>&1
  mv "$dir/$name.partial.safetensors" "$dir/$name.safetensors"
  tail -n 1 "$dir/$name.log"
}

all_variants() {  # instrument
  local inst=$1
  if ((EPOCHS != 30 || PATIENCE != 10)); then
    train_variant "$inst" final_same_budget "dataset-$FEATURES" --pca-k 15
  fi
  for f in mfcc28 semitone; do
    train_variant "$inst" "${f}_generated" "generated-$f" --pca-k 15
    train_variant "$inst" "${f}_real" "dataset-$f" --pca-k 15
    for ms in 100 200 300; do
      train_variant "$inst" "${f}_real_delay_$ms" "dataset-$f" --pca-k 15 --delay-ms "$ms"
    done
  done
  train_variant "$inst" frames_not_dropped dataset-no-filter --pca-k 15
  train_variant "$inst" half_data dataset-half --pca-k 15
  train_variant "$inst" pca_5 "dataset-$FEATURES" --pca-k 5
  train_variant "$inst" pca_30 "dataset-$FEATURES" --pca-k 30
  train_variant "$inst" dropout_0 "dataset-$FEATURES" --pca-k 15 --dropout 0
  train_variant "$inst" dropout_0.6 "dataset-$FEATURES" --pca-k 15 --dropout 0.6
  train_variant "$inst" seq_200 "dataset-$FEATURES" --pca-k 15 --seq-len 200
  train_variant "$inst" no_delay "dataset-$FEATURES" --pca-k 15 --delay-ms 0
  train_variant "$inst" upsampling_2x dataset-upsample-2 --pca-k 15
}

# name, instrument, then build_models.sh's settings.
# Session 5's rows were one change from its defaults (RENDERS=1, 30 epochs);
# session 6 made RENDERS=2 and the piano's 45 epochs the defaults (the shipped
# models: piano_real48x2_lstm_400ms with 45 epochs, violin_real48x2_bilstm)
# and added its rows. EPOCHS (ABLATION_EPOCHS) applies to every row unless the row sets it.
# Session 8 made 96 real pieces the piano's default (the violin keeps 48), so
# the piano rows named real48 say REAL_PIECES=48, and added its rows.
# Session 9 made the velocity term (weight 10) the piano's default; its rows
# vary the weight (0 is session 8's shipped setting) and the training chunks.
# Session 10 made chunks of 800 in batches of 8 and 60 epochs the piano's
# defaults, so the earlier rows name their chunks and epochs (and the rows
# before session 9 the loss without the velocity term); its rows vary the
# chunks, the epochs, the schedule, the seed and the features (their patience
# 15, as they were trained). Session 11's rows vary the network (the
# bidirectional row was stopped at epoch 43 of 60 by hand, its real-music error
# no better at epochs 16, 28 and 42), the real pieces (all 170 of the split's
# training side), their transposition, the seed, and the violin's chunks.
# Session 12's rows arrange the left hand of the last render of each real
# piece (a2b synth --arrange): of two renders (the second arranged), and of
# three (the third). Its first two rows, arranged with the left hand at its
# written velocity (commit bb4c263, seeds 1 and 2), are in models/README.md;
# the arrangement now plays the accompaniment under the melody.
# Session 13's rows vary the delay (600, 800 ms) and the velocity weight (5).
# Session 14's validate and keep a moving average of the weights (β 0.998,
# about 500 of the piano's 143 steps an epoch; seeds 1 and 2, and the violin),
# hear MFCC-28 beside the semitone set (stopped by hand after 31 epochs), and
# retrain the violin with its defaults on takes made again that session (the
# synthetic violinist had changed since the shipped model's takes).
# Session 15's validate on whole pieces (a2b train since session 15; the
# datasets must be made by that session's a2b dataset, which records each
# take's piece): the piano with its patience of 10 and, seed 2, with 60 (every
# epoch; seed 1 with 60 kept the same epoch 25 as with 10), the violin with the
# moving average (seeds 1 and 2). Both are
# the violin's defaults since then, so its earlier rows set VIOLIN_EMA_DECAY=0
# VIOLIN_VALIDATION=chunks; the piano's default stays chunks.
ROUND2=(
  "piano_real48_lstm_400ms piano RENDERS=1 REAL_PIECES=48 PIANO_SEQ_LEN=60 PIANO_BATCH=100 PIANO_VELOCITY_WEIGHT=0"
  "piano_real48_bilstm piano PIANO_NETWORK=bilstm RENDERS=1 REAL_PIECES=48 PIANO_SEQ_LEN=60 PIANO_BATCH=100 PIANO_VELOCITY_WEIGHT=0"
  "piano_real48_lstm_200ms piano PIANO_DELAY_MS=200 RENDERS=1 REAL_PIECES=48 PIANO_SEQ_LEN=60 PIANO_BATCH=100 PIANO_VELOCITY_WEIGHT=0"
  "piano_real48x2_lstm_200ms piano PIANO_DELAY_MS=200 REAL_PIECES=48 PIANO_SEQ_LEN=60 PIANO_BATCH=100 PIANO_VELOCITY_WEIGHT=0"
  "piano_real48x2_lstm_400ms_30epochs piano EPOCHS=30 REAL_PIECES=48 PIANO_SEQ_LEN=60 PIANO_BATCH=100 PIANO_VELOCITY_WEIGHT=0"
  "piano_real48x2_lstm_400ms piano REAL_PIECES=48 PIANO_SEQ_LEN=60 PIANO_BATCH=100 PIANO_VELOCITY_WEIGHT=0"
  "piano_real48x2_bilstm piano PIANO_NETWORK=bilstm REAL_PIECES=48 PIANO_SEQ_LEN=60 PIANO_BATCH=100 PIANO_VELOCITY_WEIGHT=0"
  "piano_real48x2_semitone_400ms piano PIANO_FEATURES=semitone REAL_PIECES=48 PIANO_SEQ_LEN=60 PIANO_BATCH=100 PIANO_VELOCITY_WEIGHT=0"
  "violin_real48_bilstm violin RENDERS=1 VIOLIN_EMA_DECAY=0 VIOLIN_VALIDATION=chunks"
  "violin_real48_lstm_24ms violin VIOLIN_NETWORK=lstm VIOLIN_DELAY_MS=24 RENDERS=1 VIOLIN_EMA_DECAY=0 VIOLIN_VALIDATION=chunks"
  "violin_real96x2_bilstm violin REAL_PIECES=96 VIOLIN_EMA_DECAY=0 VIOLIN_VALIDATION=chunks"
  "piano_velocity_weight_0 piano PIANO_VELOCITY_WEIGHT=0 PIANO_SEQ_LEN=60 PIANO_BATCH=100 EPOCHS=45"
  "piano_velocity_weight_3 piano PIANO_VELOCITY_WEIGHT=3 PIANO_SEQ_LEN=60 PIANO_BATCH=100 EPOCHS=45"
  "piano_velocity_weight_6 piano PIANO_VELOCITY_WEIGHT=6 PIANO_SEQ_LEN=60 PIANO_BATCH=100 EPOCHS=45"
  "piano_velocity_weight_10 piano PIANO_SEQ_LEN=60 PIANO_BATCH=100 EPOCHS=45"
  "piano_velocity_weight_30 piano PIANO_VELOCITY_WEIGHT=30 PIANO_SEQ_LEN=60 PIANO_BATCH=100 EPOCHS=45"
  "violin_velocity_weight_3 violin VIOLIN_VELOCITY_WEIGHT=3 VIOLIN_EMA_DECAY=0 VIOLIN_VALIDATION=chunks"
  "violin_seq_200 violin VIOLIN_SEQ_LEN=200 VIOLIN_EMA_DECAY=0 VIOLIN_VALIDATION=chunks"
  "piano_velocity_weight_10_seq_200_batch_100 piano PIANO_SEQ_LEN=200 PIANO_BATCH=100 EPOCHS=45"
  "piano_velocity_weight_10_seq_200_batch_30 piano PIANO_SEQ_LEN=200 PIANO_BATCH=30 EPOCHS=45"
  "piano_velocity_weight_0_seq_200_batch_30 piano PIANO_VELOCITY_WEIGHT=0 PIANO_SEQ_LEN=200 PIANO_BATCH=30 EPOCHS=45"
  "piano_velocity_weight_10_seq_400_batch_15 piano PIANO_SEQ_LEN=400 PIANO_BATCH=15 EPOCHS=45"
  "piano_seq_400_batch_15_70_epochs piano PIANO_SEQ_LEN=400 PIANO_BATCH=15 EPOCHS=70 PIANO_PATIENCE=15"
  "piano_seq_400_batch_15_cosine_60_epochs piano PIANO_SEQ_LEN=400 PIANO_BATCH=15 EPOCHS=60 PIANO_PATIENCE=60 PIANO_LR_SCHEDULE=cosine"
  "piano_seq_800_batch_8_seed_2 piano SEED=2 EPOCHS=60 PIANO_PATIENCE=15"
  "piano_seq_800_batch_8_semitone piano PIANO_FEATURES=semitone EPOCHS=60 PIANO_PATIENCE=15"
  "piano_seq_1600_batch_4 piano PIANO_SEQ_LEN=1600 PIANO_BATCH=4 EPOCHS=60 PIANO_PATIENCE=15"
  "piano_seq_800_batch_8_dropout_0.25 piano PIANO_DROPOUT=0.25 EPOCHS=60 PIANO_PATIENCE=15"
  "piano_seq_800_batch_8_bidirectional piano PIANO_NETWORK=bilstm EPOCHS=60 PIANO_PATIENCE=15"
  "piano_seq_800_batch_8_real170x2 piano PIANO_REAL_PIECES=170 EPOCHS=60 PIANO_PATIENCE=15"
  "piano_seq_800_batch_8_real170x2_transposed piano PIANO_REAL_PIECES=170 PIANO_TRANSPOSE=1 EPOCHS=60 PIANO_PATIENCE=15"
  "piano_seq_800_batch_8_real170x2_transposed_seed_2 piano PIANO_REAL_PIECES=170 PIANO_TRANSPOSE=1 SEED=2 EPOCHS=60 PIANO_PATIENCE=15"
  "violin_seq_800_batch_8 violin VIOLIN_SEQ_LEN=800 VIOLIN_BATCH=8 EPOCHS=40 VIOLIN_EMA_DECAY=0 VIOLIN_VALIDATION=chunks"
  "piano_seq_800_batch_8_arranged piano PIANO_ARRANGE=1 EPOCHS=60 PIANO_PATIENCE=15"
  "piano_seq_800_batch_8_real96x3_arranged piano PIANO_ARRANGE=1 RENDERS=3 EPOCHS=60 PIANO_PATIENCE=15"
  "piano_seq_800_batch_8_delay_600 piano PIANO_DELAY_MS=600 EPOCHS=60 PIANO_PATIENCE=15"
  "piano_seq_800_batch_8_delay_800 piano PIANO_DELAY_MS=800 EPOCHS=60 PIANO_PATIENCE=15"
  "piano_seq_800_batch_8_velocity_weight_5 piano PIANO_VELOCITY_WEIGHT=5 EPOCHS=60 PIANO_PATIENCE=15"
  "piano_seq_800_batch_8_ema_0.998 piano PIANO_EMA_DECAY=0.998 EPOCHS=60 PIANO_PATIENCE=15"
  "piano_seq_800_batch_8_ema_0.998_seed_2 piano PIANO_EMA_DECAY=0.998 SEED=2 EPOCHS=60 PIANO_PATIENCE=15"
  "piano_seq_800_batch_8_mfcc28+semitone piano PIANO_FEATURES=mfcc28+semitone EPOCHS=60 PIANO_PATIENCE=15"
  "violin_session_14_takes violin VIOLIN_EMA_DECAY=0 VIOLIN_VALIDATION=chunks"
  "violin_ema_0.998 violin VIOLIN_EMA_DECAY=0.998 VIOLIN_VALIDATION=chunks"
  "piano_seq_800_batch_8_validated_on_whole_pieces piano PIANO_VALIDATION=pieces"
  "piano_seq_800_batch_8_validated_on_whole_pieces_patience_60_seed_2 piano PIANO_VALIDATION=pieces PIANO_PATIENCE=60 SEED=2"
  "violin_ema_0.998_validated_on_whole_pieces violin VIOLIN_EMA_DECAY=0.998"
  "violin_ema_0.998_validated_on_whole_pieces_seed_2 violin VIOLIN_EMA_DECAY=0.998 SEED=2"
)
round2_row() {  # name instrument settings...
  local name=$1 inst=$2 dir=$WORK/rows/$1
  shift 2
  [ -f "$dir/$inst.safetensors" ] && return
  # Rows are single networks, as before session 18's pair (a row may set PIANO_PAIR=1).
  env EPOCHS="$EPOCHS" PIANO_PAIR=0 "$@" INSTRUMENTS="$inst" A2B_MODELS="$dir" scripts/build_models.sh
}
for row in "${ROUND2[@]}"; do
  read -r -a r <<< "$row"
  round2_row "${r[@]}"
done
[ -n "${ROUND2_ONLY:-}" ] && exit 0

start=$(date +%s)
for inst in piano violin; do
  dataset_variant "$inst" dataset-no-filter "$FEATURES" --no-filter
  dataset_variant "$inst" dataset-half "$FEATURES" --fraction 0.5
  dataset_variant "$inst" dataset-upsample-2 "$FEATURES" --upsample 2
  for f in mfcc28 semitone; do
    generated_only "$inst" "$f"
    dataset_variant "$inst" "dataset-$f" "$f"
  done
done
echo "== datasets ready after $(( $(date +%s) - start )) s"
all_variants piano &
p1=$!
all_variants violin &
p2=$!
wait $p1
wait $p2
echo "== ablations trained in $(( $(date +%s) - start )) s (epochs <= $EPOCHS, patience $PATIENCE)"
