#!/usr/bin/env bash
# Regenerates the evaluation reports (docs/metrics.md defines every number):
#
#   docs/eval/<instrument>/report.md             the headline: real music (docs/eval/<instrument>/scores)
#   docs/eval/<instrument>/as-baked/report.md    the same, the prediction smoothed as a bake smooths it
#   docs/eval/<instrument>/generator/report.md   the second table: score-generator pieces
#
#   scripts/eval_report.sh [piano|violin]…   # both by default; A2B_BUILD, A2B_WORK as in build_models.sh
#
# A2B_MODELS=DIR evaluates the models there instead of models/, and
# A2B_REPORTS=DIR writes the reports there instead of docs/eval (to compare
# before replacing what is committed). The variants of scripts/ablations.sh
# that have been trained (in $A2B_WORK/<instrument>/ablations) are further
# rows of the generator table.
#
# docs/eval/<instrument>/ablation.md is the ablation table on real music: the
# final model and every row of scripts/ablations.sh's second round that has
# been trained ($A2B_WORK/rows/<name>/<instrument>.safetensors, each evaluated
# once into $A2B_WORK/row-evals/<name>, no video), plus the rows of
# A2B_ROW_EVALS ("LABEL=DIR ...": folders of such row reports kept from
# another A2B_WORK, e.g. takes of an earlier synthetic performer; LABEL says
# which in the table). The rows of the table already in $REPORTS whose reports
# are not among these (earlier sessions' work folders, gone with their
# machines) are kept as they are (ablation_table.py --keep-rows-of).
#
# Real music: the committed test set of scripts/real_scores.py (compositions
# from the music21 corpus that no training piece shares a 12-note run with,
# plus the hand-written examples/<instrument>_phrase.mid), played by the
# synthetic performer (the truth) and rendered with MuseScore General, a
# soundfont never used in training, with the training takes' recording
# variation and camera. Generator pieces: seeds 9001-9003 (60 s, FluidR3,
# recording variation and camera) and 9004 (MuseScore General). All are
# aligned to the training's reference take and hold music only (no lead-in or
# lead-out of silence, which would flatter the error). Fig. 7's speech is
# espeak-ng reading a fixed text.
#
# Takes are rendered once (a folder with its take.json is kept): after a change
# to native/synth, remove $A2B_WORK/<instrument>/real-takes and test-takes.
#
# Time on this machine (2 cores shared with other work, takes already
# rendered): see docs/eval/README.md.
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
[ -x "$A2B" ] || { echo "eval_report.sh: $A2B is missing: build first" >&2; exit 1; }
[ -f "$HELD_OUT_SF" ] || { echo "eval_report.sh: $HELD_OUT_SF is missing: apt-get install musescore-general-soundfont" >&2; exit 1; }
command -v espeak-ng >/dev/null || { echo "eval_report.sh: espeak-ng is missing: apt-get install espeak-ng" >&2; exit 1; }
start=$(date +%s)

SPEECH=$WORK/speech.wav
if [ ! -f "$SPEECH" ]; then
  mkdir -p "$WORK"
  espeak-ng -v en -s 150 -w "$SPEECH.tmp.wav" "$(printf '%s ' \
    "The evaluation feeds the model sounds it never heard in training." \
    "Noise, a sweep, drums, silence, and this voice, reading a plain text at an even pace." \
    "A model that learned the music should keep its performer nearly still while it listens to words." \
    "The paper asks the same of random noise, and this report asks it of every sound here." \
    "One, two, three, four, five, six, seven, eight, nine, ten.")"
  mv "$SPEECH.tmp.wav" "$SPEECH"
fi

synth_take() {  # instrument out-dir synth-options…
  local inst=$1 out=$2
  shift 2
  [ -f "$out/take.json" ] || "$A2B" synth --instrument "$inst" --split test --out "$out" --quiet "$@"
}

insts=("$@")
((${#insts[@]})) || insts=(piano violin)
for inst in "${insts[@]}"; do
  case $inst in piano | violin) ;; *) echo "eval_report.sh: '$inst' is not piano or violin" >&2; exit 1 ;; esac
  # The training's reference take (scripts/build_models.sh makes the same one: seed base + 999).
  ref=$WORK/$inst/reference base=0
  [ "$inst" = violin ] && base=100
  [ -f "$ref/take.json" ] || "$A2B" synth --instrument "$inst" --generate 30 --seed $((base + 999)) --out "$ref" --quiet
  model=$MODELS/$inst.safetensors
  # The test sets are computed with the final model's feature set (a2b eval compares only models of one set).
  set_of() { "$A2B" model info "$1" | awk '$1 == "feature_set" { print $2 }'; }
  features=$(set_of "$model")
  features=${features:-mfcc28}

  # Real music: every committed test score, MuseScore General, the training's variation and camera.
  R=$WORK/$inst/real-takes
  mkdir -p "$R"
  first="" seed=7000
  for mid in docs/eval/$inst/scores/*.mid; do
    name=$(basename "$mid" .mid) seed=$((seed + 1))  # a recording and camera per piece
    synth_take "$inst" "$R/$name" --score "$mid" --soundfont "$HELD_OUT_SF" --vary --camera --seed "$seed"
    [ -n "$first" ] || first=$R/$name
  done
  "$A2B" dataset "$R" --reference "$ref" --split test -o "$WORK/$inst/real-test-$features" --features "$features" --quiet
  mkdir -p "$REPORTS/$inst"
  note="Real music: the pieces of docs/eval/$inst/scores/manifest.json (scripts/real_scores.py; sources, parts and excerpts there) and the hand-written examples/${inst}_phrase.mid, played by the synthetic performer (the truth), rendered with MuseScore General (a soundfont not in training) with recording variation and camera. Model: $model. The generator pieces' table: [generator/report.md](generator/report.md)."
  "$A2B" eval --test "${WORK#"$ROOT"/}/$inst/real-test-$features" --takes "${R#"$ROOT"/}" --out "$REPORTS/$inst" \
    --title "a2b $inst: real music, held out" --video-audio "$first/audio.wav" --speech "$SPEECH" --note "$note" \
    "final=$model"

  # The same pieces scored as a bake uses the prediction: after its default
  # 6 Hz smoothing (a2b bake --smoothing), which is what the rig is posed from.
  "$A2B" eval --test "${WORK#"$ROOT"/}/$inst/real-test-$features" --takes "${R#"$ROOT"/}" --out "$REPORTS/$inst/as-baked" \
    --title "a2b $inst: real music, held out, the prediction as a bake smooths it" --speech "$SPEECH" --smoothing 6 \
    --video-audio "$first/audio.wav" --video-seconds 10 \
    --note "The headline report's pieces and model ([../report.md](../report.md)), the prediction smoothed as a2b bake smooths it before the rig is posed (6 Hz, its default)." \
    "final=$model"

  # The ablation table: the final model, then the rows.
  ablation=("final (models/$inst.safetensors)=$REPORTS/$inst")
  for row in "$WORK"/rows/*/"$inst.safetensors"; do
    [ -f "$row" ] || continue
    [ -f "${row%.safetensors}.checkpoint.safetensors" ] && continue  # still training
    [ "$(set_of "$row")" = "$features" ] || continue
    name=$(basename "$(dirname "$row")") out=$WORK/row-evals/$(basename "$(dirname "$row")")
    [ -f "$out/report.md" ] || "$A2B" eval --test "$WORK/$inst/real-test-$features" --takes "$R" --out "$out" \
      --title "row $name" --speech "$SPEECH" "final=$row"
    ablation+=("$name=$out")
  done
  for extra in ${A2B_ROW_EVALS:-}; do
    label=${extra%%=*}
    for out in "${extra#*=}"/"$inst"_*/; do
      [ -f "$out/report.md" ] && ablation+=("$(basename "$out") ($label)=$out")
    done
  done
  # The rows of the table already there whose reports are not at hand (earlier sessions' work folders) stay.
  keep=()
  [ -f "$REPORTS/$inst/ablation.md" ] && keep=(--keep-rows-of "$REPORTS/$inst/ablation.md")
  /usr/bin/python3 scripts/ablation_table.py --instrument "$inst" --out "$REPORTS/$inst/ablation.md" "${keep[@]}" \
    --intro "Features x look-ahead x data on the real-music test set of [report.md](report.md), each row one change (models/README.md says which). Every number is a2b eval's (docs/metrics.md), read from each row's own report by scripts/ablation_table.py." \
    "${ablation[@]}"

  # Generator pieces: the second, clearly labelled table (with the ablation variants).
  G=$WORK/$inst/test-takes
  mkdir -p "$G"
  for seed in 9001 9002 9003; do
    synth_take "$inst" "$G/generated_$seed" --generate 60 --seed "$seed" --soundfont "$FLUID" --vary --camera
  done
  synth_take "$inst" "$G/musescore_9004" --generate 60 --seed 9004 --soundfont "$HELD_OUT_SF" --vary --camera
  rm -rf "$G/a_handwritten"  # the hand-written example is a real-music test piece now
  "$A2B" dataset "$G" --reference "$ref" --split test -o "$WORK/$inst/test-$features" --features "$features" --quiet
  rows=("final=$model")
  for name in final_same_budget frames_not_dropped half_data pca_5 pca_30 dropout_0 dropout_0.6 seq_200 no_delay upsampling_2x; do
    variant=$WORK/$inst/ablations/$name.safetensors
    [ -f "$variant" ] && [ "$(set_of "$variant")" = "$features" ] && rows+=("${name//_/ }=$variant")
  done
  note="GENERATOR PIECES, not real music: the score generator of the training takes (a2b synth --generate), seeds 9001-9003 with FluidR3 (a training soundfont) and recording variation, 9004 with MuseScore General. The headline is the real-music report, [../report.md](../report.md)."
  if ((${#rows[@]} > 1)); then
    note+=" The other rows are the variants of the paper's Tables 1-2, each changing one setting of the final model (scripts/ablations.sh, with the final model's seed within a smaller epoch budget; final same budget = the final model's settings trained within that budget)."
  fi
  mkdir -p "$REPORTS/$inst/generator"
  "$A2B" eval --test "${WORK#"$ROOT"/}/$inst/test-$features" --takes "${G#"$ROOT"/}" --out "$REPORTS/$inst/generator" \
    --title "a2b $inst: generator pieces (second table)" --video-audio "$G/generated_9001/audio.wav" --speech "$SPEECH" \
    --note "$note" "${rows[@]}"
done
# a2b writes PNGs with stored (uncompressed) zlib blocks; deflate them for git.
for png in "$REPORTS"/*/*.png "$REPORTS"/*/generator/*.png "$REPORTS"/*/as-baked/*.png "$MODELS"/*.curve.png; do
  ffmpeg -y -loglevel error -i "$png" -compression_level 9 "$png.tmp.png" && mv "$png.tmp.png" "$png"
done
echo "eval_report.sh: both reports in $REPORTS in $(($(date +%s) - start)) s"
