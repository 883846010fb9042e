#!/usr/bin/env python3
"""Regenerates the README's pictures, docs/img/*.png, from the project's own
commands (`bash scripts/dev pictures` builds first, then runs this):

    /usr/bin/python3 scripts/make_pictures.py            # rewrite docs/img/ where a picture changed
    /usr/bin/python3 scripts/make_pictures.py --check    # regenerate elsewhere, compare, exit 1 if one differs
    /usr/bin/python3 scripts/make_pictures.py --list     # each picture and the command that makes it

A2B_BUILD=DIR picks the build (default build/). Renders are Workbench at a
fixed size, screenshots come from a fixed-size virtual screen, the eval stills
are read from docs/eval/*/skeleton.mp4 (scripts/eval_report.sh writes it):
nothing depends on the time or the machine, so a second run only sees
rendering noise. A picture is rewritten only when it differs from the one in
docs/img/ by more than that noise, so a run on unchanged code leaves
`git status` clean.
"""
import argparse
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
BUILD = pathlib.Path(os.environ.get("A2B_BUILD", ROOT / "build")).resolve()
IMG = ROOT / "docs" / "img"
HEADLESS = BUILD / "addon" / "a2b_blender" / "headless.py"
sys.path.insert(0, str(ROOT / "tests" / "blender"))

from ui_window import read_rgb, run_ui_session, synth_violin_phrase  # noqa: E402

SKELETON_SECONDS = (2.0, 5.0, 8.0)  # stills taken from the eval video
# The performer's part of the video's 960 x 540 frame, with a grey rule either side.
SKELETON_CROP = "crop=480:340:240:100,pad=484:340:2:0:0xBBBBBB"
# Rendering noise: the share of pixels allowed to differ by more than 24 levels
# in some channel (software OpenGL antialiasing, a path shown in a text field).
NOISE_PIXELS = 0.005


def headless_render(instrument, audio, png, work):
    subprocess.run(["blender", "-b", "--factory-startup", "--python-exit-code", "1", "-P", str(HEADLESS), "--",
                    "--audio", str(audio), "--instrument", instrument, "--out", str(work / f"{instrument}.blend"),
                    "--render", str(png)], check=True, capture_output=True, text=True, cwd=str(work))


def optimise(source, png, width=None):
    """Writes `source` as a 256-colour PNG (no dithering, so noise stays local), scaled to
    `width` if given: Blender's full-colour PNGs are three times larger."""
    scale = f"scale={width}:-2:flags=area," if width else ""
    subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-i", str(source), "-vf",
                    f"{scale}split[a][b];[a]palettegen=max_colors=256:stats_mode=full[p];[b][p]paletteuse=dither=none",
                    "-compression_level", "9", str(png)], check=True)


def make_pianist(png, work):
    headless_render("piano", ROOT / "examples" / "piano_phrase.flac", work / "pianist.png", work)
    optimise(work / "pianist.png", png)


def make_violinist(png, work):
    headless_render("violin", synth_violin_phrase(BUILD / "a2b", work), work / "violinist.png", work)
    optimise(work / "violinist.png", png)


def make_panel(png, work):
    session = run_ui_session(work, BUILD / "addon", synth_violin_phrase(BUILD / "a2b", work), "violin")
    if session.result is None or session.draw_errors():
        raise SystemExit("make_pictures.py: the UI session failed:\n" + session.output[-4000:])
    optimise(session.after, png, width=1280)


def make_skeleton(instrument):
    def make(png, work):
        video = ROOT / "docs" / "eval" / instrument / "skeleton.mp4"
        stills = []
        duration = float(subprocess.run(["ffprobe", "-v", "error", "-show_entries", "format=duration", "-of", "csv=p=0",
                                         str(video)], check=True, capture_output=True, text=True).stdout)
        # A video shorter than the stills' times (the report's first test run can be short) gives
        # stills at the same fractions of its own length.
        scale = min(1.0, 0.95 * duration / max(SKELETON_SECONDS))
        for i, seconds in enumerate(s * scale for s in SKELETON_SECONDS):
            still = work / f"{instrument}_still_{i}.png"
            subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-ss", f"{seconds}", "-i", str(video),
                            "-frames:v", "1", "-vf", SKELETON_CROP, str(still)], check=True)
            stills += ["-i", str(still)]
        subprocess.run(["ffmpeg", "-y", "-loglevel", "error", *stills, "-filter_complex", "hstack=inputs=3",
                        "-compression_level", "9", str(png)], check=True)
    return make


def make_sync(png, work):
    plots = [str(ROOT / "docs" / "eval" / inst / "fig8_sync.png") for inst in ("piano", "violin")]
    subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-i", plots[0], "-i", plots[1], "-filter_complex",
                    "vstack=inputs=2", "-compression_level", "9", str(png)], check=True)


HEADLESS_COMMAND = ("blender -b --factory-startup --python-exit-code 1 -P build/addon/a2b_blender/headless.py -- "
                    "--audio {audio} --instrument {instrument} --out scene.blend --render frame.png")
EVAL_COMMAND = "a2b eval --test … --out docs/eval/{instrument} … final=models/{instrument}.safetensors"
# name: (the command that makes it, as the README quotes it; the function here that runs it)
PICTURES = {
    "pianist.png": (HEADLESS_COMMAND.format(audio="examples/piano_phrase.flac", instrument="piano"), make_pianist),
    "violinist.png": (HEADLESS_COMMAND.format(audio="violin_phrase.wav", instrument="violin"), make_violinist),
    "panel.png": ("/usr/bin/python3 -m pytest tests/blender/test_ui_window.py", make_panel),
    "skeleton_piano.png": (EVAL_COMMAND.format(instrument="piano"), make_skeleton("piano")),
    "skeleton_violin.png": (EVAL_COMMAND.format(instrument="violin"), make_skeleton("violin")),
    "sync.png": ("scripts/eval_report.sh", make_sync),
}


def differing_share(a, b):
    """The share of pixels that differ by more than 24 levels in some channel (1.0 if the sizes differ)."""
    x, y = read_rgb(a), read_rgb(b)
    if x.shape != y.shape:
        return 1.0
    return float((np.abs(x.astype(np.int16) - y.astype(np.int16)).max(axis=2) > 24).mean())


def regenerate(out, work):
    """Makes every picture in `out`; returns {name: share of pixels that differ from docs/img/}."""
    shares = {}
    for name, (_, make) in PICTURES.items():
        print(f"== {name}", flush=True)
        make(out / name, work)
        committed = IMG / name
        shares[name] = differing_share(out / name, committed) if committed.exists() else 1.0
    return shares


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="compare with docs/img/ instead of writing there")
    parser.add_argument("--list", action="store_true", help="print each picture and its command")
    args = parser.parse_args()
    if args.list:
        for name, (command, _) in PICTURES.items():
            print(f"docs/img/{name}\t{command}")
        return 0
    if not HEADLESS.exists():
        raise SystemExit(f"make_pictures.py: {HEADLESS} is missing: build first (bash scripts/dev pictures)")
    work = BUILD / "pictures"  # a fixed place: the panel shows the audio file's path
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    with tempfile.TemporaryDirectory() as fresh:
        fresh = pathlib.Path(fresh)
        shares = regenerate(fresh, work)
        changed = [name for name, share in shares.items() if share > NOISE_PIXELS]
        for name, share in shares.items():
            print(f"{name}: {share:.3%} of pixels differ from docs/img/{name}"
                  f"{' (changed)' if name in changed else ''}")
        if args.check:
            if changed:
                print(f"make_pictures.py: {', '.join(changed)} no longer match the code: "
                      "run bash scripts/dev pictures and commit docs/img/", file=sys.stderr)
                return 1
            return 0
        IMG.mkdir(parents=True, exist_ok=True)
        for name in changed:
            shutil.copyfile(fresh / name, IMG / name)
        print(f"wrote {len(changed)} of {len(shares)} pictures to docs/img/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
