#!/usr/bin/env bash
# Regenerates docs/solve/ (the IK measured in 3D, issue "A performer who plays"):
# for a training-side piece of each instrument (docs/solve/scores/, written
# from the music21 corpus: a Bach chorale for the piano, the first violin of
# a Haydn quartet), `a2b solve-report` on the synthetic performer's TRUE
# keypoints and on the keypoints the shipped model PREDICTS from the same
# performance's audio (the violin's bow planned from that audio, as a bake
# does); contact sheets of both solves (Workbench: piano side and back, violin
# front, chin, side and above). Run from anywhere:
#     bash scripts/solve_report.sh        (A2B_BUILD=DIR picks the build, default build/)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${A2B_BUILD:-build}
A2B=$BUILD/a2b
BPY=$BUILD/venvs/bpy-4.5.15/bin/python   # scripts/dev makes it (bpy from PyPI)
OUT=docs/solve
WORK=$BUILD/solve
mkdir -p "$WORK"
{
  echo "# The solve in 3D"
  echo
  echo "Written by \`bash scripts/solve_report.sh\` (\`a2b solve-report\`, then \`scripts/solve_contact_sheet.py\`)."
  echo "Each table measures the rig's solved poses at 24 fps; \"true\" solves the synthetic performer's own"
  echo "keypoints, \"predicted\" the keypoints the shipped model predicts from that performance's audio."
  echo
} > "$WORK/report.md"
for entry in "piano bach_bwv66.6_chorale" "violin haydn_quartet_violin1"; do
  read -r inst name <<< "$entry"
  score=$OUT/scores/$name.mid
  "$A2B" solve-report --score "$score" --instrument "$inst" -o "$OUT/$inst-true.json" \
    --markdown "$WORK/$inst-true.md" --glb "$WORK/$inst-true.glb" --title "$inst, $name, true keypoints" > /dev/null
  "$A2B" synth --instrument "$inst" --score "$score" --out "$WORK/$inst-take" --quiet
  "$A2B" predict "$WORK/$inst-take/audio.wav" --model "models/$inst.safetensors" -o "$WORK/$inst-predicted.npy"
  # --audio: the violin's bow planned from the take's sound, as a2b bake plans it (the piano has no bow).
  audio=()
  [ "$inst" = violin ] && audio=(--audio "$WORK/$inst-take/audio.wav")
  "$A2B" solve-report --score "$score" --instrument "$inst" --keypoints "$WORK/$inst-predicted.npy" \
    "${audio[@]}" -o "$OUT/$inst-predicted.json" --markdown "$WORK/$inst-predicted.md" \
    --glb "$WORK/$inst-predicted.glb" --title "$inst, $name, predicted keypoints (as baked)" > /dev/null
  cat "$WORK/$inst-true.md" "$WORK/$inst-predicted.md" >> "$WORK/report.md"
  for kind in true predicted; do
    "$BPY" scripts/solve_contact_sheet.py "$WORK/$inst-$kind.glb" "$inst" "$OUT/$inst-$kind" 2>&1 | grep solve_contact_sheet
  done
done
mv "$WORK/report.md" "$OUT/report.md"
echo "wrote $OUT/report.md"
