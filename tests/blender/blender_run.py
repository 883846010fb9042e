"""Runs Python snippets inside real Blender: Debian's `blender --background`
(3.4, legacy actions) and the official `bpy` modules 4.5 LTS and 5.0 from PyPI
(slotted actions; 5.0 without Action.fcurves), each in its own virtual
environment under build/venvs/ (made by scripts/dev test)."""
import json
import os
import pathlib
import shutil
import subprocess
import textwrap

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("A2B_BUILD", ROOT / "build")).resolve()
VENVS = pathlib.Path(os.environ.get("A2B_BPY_VENVS", BUILD / "venvs"))
BLENDER = shutil.which("blender")
BPY_VERSIONS = {"bpy-4.5": "4.5.15", "bpy-5.0": "5.0.1"}
RUNNERS = ["blender-3.4", *BPY_VERSIONS]
MARKER = "A2B-RESULT:"

PREAMBLE = f"""
import json, sys
import bpy
bpy.ops.wm.read_factory_settings(use_empty=True)
sys.path.insert(0, {str(BUILD / "addon")!r})
def result(obj):
    print({MARKER!r} + json.dumps(obj), flush=True)
"""


def command(runner, script):
    if runner == "blender-3.4":
        if BLENDER is None:
            raise AssertionError("Debian's blender is not installed: run scripts/dev test")
        return [BLENDER, "--background", "--factory-startup", "--python-exit-code", "1", "--python", str(script)]
    python = VENVS / f"bpy-{BPY_VERSIONS[runner]}" / "bin" / "python"
    if not python.exists():
        raise AssertionError(f"{python} is missing: scripts/dev test makes the bpy virtual environments")
    return [str(python), str(script)]


def run_in_blender(code, tmp_path, runner="blender-3.4", timeout=600):
    """Executes `code` in the given Blender; the code calls result(obj) once to
    hand a JSON-able object back. Raises with Blender's output when it fails."""
    script = pathlib.Path(tmp_path) / f"script_{runner}.py"
    source = PREAMBLE + textwrap.dedent(code)
    if runner != "blender-3.4":
        # The bpy 4.5 module can deadlock in its exit handlers once the sound
        # system has been used (GlobalState's destructor waits on its audio
        # close thread): leave without them, output flushed.
        source += "\nsys.stdout.flush(); sys.stderr.flush()\nimport os; os._exit(0)\n"
    compile(source, str(script), "exec")  # Blender 3.4 exits 0 on a script's syntax error
    script.write_text(source)
    proc = subprocess.run(command(runner, script), capture_output=True, text=True, timeout=timeout,
                          cwd=str(tmp_path))
    lines = [line for line in proc.stdout.splitlines() if line.startswith(MARKER)]
    if proc.returncode != 0 or not lines:
        raise AssertionError(f"{runner} exited {proc.returncode}\n--- stdout\n{proc.stdout[-4000:]}\n"
                             f"--- stderr\n{proc.stderr[-4000:]}")
    return json.loads(lines[-1][len(MARKER):])
