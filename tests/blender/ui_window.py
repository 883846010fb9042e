"""Debian's Blender in a real window: xvfb-run gives it a virtual screen
(Blender draws its UI there with Mesa's software OpenGL) and ui_driver.py
works the add-on inside it. Used by test_ui_window.py and by
scripts/make_pictures.py for the README's panel picture."""
import json
import pathlib
import shutil
import subprocess
from dataclasses import dataclass

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
DRIVER = HERE / "ui_driver.py"
SCREEN = (1600, 900)
MARKER = "A2B-UI-RESULT:"
# What Blender prints when a panel's draw() fails: a Python traceback, or the
# layout's own complaints about a property or operator that is not there.
DRAW_ERROR_SIGNS = ("Traceback (most recent call last)", "property not found", "unknown operator",
                    "A2B-UI-FAILED")


@dataclass
class UiSession:
    result: dict  # what ui_driver.py handed back; None when it did not get to the end
    output: str  # Blender's stdout and stderr
    before: pathlib.Path  # screenshot of the window with the a2b tab open, before the performer
    after: pathlib.Path  # screenshot after the bake, the middle frame posed

    def draw_errors(self):
        lines = self.output.splitlines()
        return [line for line in lines if any(sign in line for sign in DRAW_ERROR_SIGNS)]


def missing_tools():
    """The programs the session needs that this machine lacks (scripts/dev test installs them)."""
    return [tool for tool in ("blender", "xvfb-run", "xauth", "ffmpeg") if shutil.which(tool) is None]


def synth_violin_phrase(cli, folder):
    """examples/violin_phrase.mid played by a2b synth's FluidSynth violin, as violin_phrase.wav in `folder`."""
    folder = pathlib.Path(folder)
    take = folder / "violin_take"
    subprocess.run([str(cli), "synth", "--instrument", "violin", "--score", str(ROOT / "examples" / "violin_phrase.mid"),
                    "--out", str(take), "--quiet"], check=True, capture_output=True, text=True)
    audio = folder / "violin_phrase.wav"
    shutil.copyfile(take / "audio.wav", audio)
    return audio


def run_ui_session(folder, addon_parent, audio, instrument, model="", timeout=600):
    folder = pathlib.Path(folder)
    before, after = folder / "ui_before.png", folder / "ui_after.png"
    args = {"addon_parent": str(addon_parent), "audio": str(audio), "instrument": instrument, "model": str(model),
            "before_png": str(before), "after_png": str(after)}
    width, height = SCREEN
    command = ["xvfb-run", "-a", "-s", f"-screen 0 {width}x{height}x24",
               shutil.which("blender"), "--factory-startup", "--enable-event-simulate",
               "--window-geometry", "0", "0", str(width), str(height),
               "--python-exit-code", "1", "--python", str(DRIVER), "--", json.dumps(args)]
    proc = subprocess.run(command, capture_output=True, text=True, timeout=timeout, cwd=str(folder))
    output = proc.stdout + proc.stderr
    lines = [line for line in proc.stdout.splitlines() if line.startswith(MARKER)]
    result = json.loads(lines[-1][len(MARKER):]) if lines else None
    return UiSession(result, output, before, after)


def read_rgb(path):
    """A PNG's pixels as uint8 [height, width, 3], decoded by ffmpeg."""
    probe = subprocess.run(["ffprobe", "-v", "error", "-select_streams", "v:0", "-show_entries",
                            "stream=width,height", "-of", "csv=p=0", str(path)],
                           capture_output=True, text=True, check=True)
    width, height = map(int, probe.stdout.strip().split(","))
    raw = subprocess.run(["ffmpeg", "-v", "error", "-i", str(path), "-f", "rawvideo", "-pix_fmt", "rgb24", "-"],
                         capture_output=True, check=True).stdout
    return np.frombuffer(raw, np.uint8).reshape(height, width, 3)
