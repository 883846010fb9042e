#!/usr/bin/env bash
# Regenerates the seed corpora of tests/fuzz/seeds/ from a2b's own generators:
# `a2b synth` (audio, MIDI, OpenPose frames, take.json), `a2b dataset` +
# `a2b train` (a model of 2 hidden units), `a2b features` and `a2b predict`
# (.npy), and the shipped rigs and bone maps. sox and ffmpeg only re-encode
# a few milliseconds of the synthesised audio into the other formats libsndfile
# reads. Seeds stay small (a few KB; the rigs are 25 KB): the fuzzer grows its
# own corpus in build-fuzz/fuzz/corpus/.
#
# usage: tests/fuzz/make_seeds.sh [A2B_BINARY]    (default: build/a2b)
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
A2B=${1:-$ROOT/build/a2b}
FINAL=$ROOT/tests/fuzz/seeds
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
# Built beside the work files and moved over the committed seeds only when
# complete, so a failed step leaves those as they were.
SEEDS=$WORK/seeds

[ -x "$A2B" ] || { echo "make_seeds.sh: $A2B is not an a2b binary (build it, or pass its path)" >&2; exit 1; }
mkdir -p "$SEEDS"/{audio,model,openpose,midi,rig,npy}

# Two short generated takes: a pianist, and a violinist whose frames miss hands
# and show a second person.
"$A2B" synth --instrument piano --out "$WORK/piano" --generate 3 --seed 1 --quiet
"$A2B" synth --instrument violin --out "$WORK/violin" --generate 3 --seed 2 --missing-hands 0.5 \
  --extra-person 0.5 --quiet

# audio: 10-20 ms of the piano take in each container and sample type.
clip="$WORK/piano/audio.wav"
sox "$clip" -b 16 "$SEEDS/audio/pcm16_mono_44k.wav" trim 0.5 0.02
sox "$clip" -e floating-point -b 32 -c 2 -r 48000 "$SEEDS/audio/float_stereo_48k.wav" trim 0.5 0.01
sox "$clip" -b 24 -r 22050 "$SEEDS/audio/pcm24_22k.aiff" trim 0.5 0.02
sox "$clip" -b 16 -r 8000 "$SEEDS/audio/pcm16_8k.flac" trim 0.5 0.05
sox "$clip" -e u-law -r 8000 "$SEEDS/audio/ulaw_8k.au" trim 0.5 0.05
ffmpeg -loglevel error -ss 0.5 -t 0.05 -i "$clip" -ar 8000 -c:a libvorbis -q:a 0 "$SEEDS/audio/vorbis_8k.ogg"
ffmpeg -loglevel error -ss 0.5 -t 0.05 -i "$clip" -c:a libopus -b:a 6k "$SEEDS/audio/opus_48k.opus"
ffmpeg -loglevel error -ss 0.5 -t 0.05 -i "$clip" -ar 8000 -c:a libmp3lame -b:a 8k "$SEEDS/audio/mp3_8k.mp3"

# model: a trained network of 2 hidden units and 1 PCA coefficient (4.6 KB).
"$A2B" dataset "$WORK/piano" -o "$WORK/ds" --quiet
"$A2B" train "$WORK/ds" -o "$SEEDS/model/tiny_piano.safetensors" --instrument piano --hidden 2 --pca-k 1 \
  --epochs 1 --seq-len 8 --batch 4 --quiet
rm -f "$SEEDS"/model/*.csv "$SEEDS"/model/*.png

# openpose: a frame of one full person, one with a second person or missing
# hands, and the sidecars.
cp "$WORK/piano/pose/frame_000000000000_keypoints.json" "$SEEDS/openpose/frame_piano.json"
for f in "$WORK"/violin/pose/*.json; do
  if [ "$(grep -o pose_keypoints_2d "$f" | wc -l)" -gt 1 ]; then cp "$f" "$SEEDS/openpose/frame_two_people.json"; break; fi
done
/usr/bin/python3 - "$WORK/violin/pose" "$SEEDS/openpose/frame_missing_hand.json" <<'PY'
import json, pathlib, shutil, sys
for f in sorted(pathlib.Path(sys.argv[1]).glob("*.json")):
    people = json.loads(f.read_text())["people"]
    if len(people) == 1 and not any(people[0]["hand_left_keypoints_2d"][2::3]):
        shutil.copy(f, sys.argv[2])
        break
PY
cp "$WORK/piano/take.json" "$SEEDS/openpose/take_piano.json"
cp "$WORK/violin/take.json" "$SEEDS/openpose/take_violin.json"

# midi: the generated scores (the violin's with modulation for vibrato) and
# the examples.
cp "$WORK/piano/score.mid" "$SEEDS/midi/generated_piano.mid"
cp "$WORK/violin/score.mid" "$SEEDS/midi/generated_violin.mid"
cp "$ROOT"/examples/*.mid "$SEEDS/midi/"

# rig: the shipped rigs (made by rigs/make_rigs.py) without indentation, and
# the bone maps.
for r in pianist violinist; do
  /usr/bin/python3 -c 'import json, sys; print(json.dumps(json.load(open(sys.argv[1])), separators=(",", ":")))' \
    "$ROOT/rigs/$r.json" > "$SEEDS/rig/$r.json"
done
cp "$ROOT"/rigs/maps/*.json "$SEEDS/rig/"

# npy: features [T, 28] and keypoints [T, 50, 2] of 50 ms, and the features
# as float64 (numpy's default dtype, which a2b converts).
sox "$clip" "$WORK/clip.wav" trim 0.5 0.05
"$A2B" features "$WORK/clip.wav" -o "$SEEDS/npy/features.npy"
rm -f "$SEEDS/npy/features.npy.json"
"$A2B" predict "$WORK/clip.wav" --model "$SEEDS/model/tiny_piano.safetensors" -o "$SEEDS/npy/keypoints.npy"
/usr/bin/python3 -c 'import numpy, sys; numpy.save(sys.argv[2], numpy.load(sys.argv[1]).astype(numpy.float64)[:2])' \
  "$SEEDS/npy/features.npy" "$SEEDS/npy/features_float64.npy"

rm -rf "$FINAL"
mv "$SEEDS" "$FINAL"
du -ab "$FINAL" | sort -k2 | awk '{printf "%8d  %s\n", $1, $2}' | sed "s|$ROOT/||"
