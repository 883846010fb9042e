"""Runs a Python snippet inside real Blender (Debian's `blender --background`
with factory settings) and returns what it printed after a marker line."""
import json
import shutil
import subprocess
import textwrap

BLENDER = shutil.which("blender")
MARKER = "A2B-RESULT:"


def run_in_blender(code, tmp_path, timeout=300):
    """Executes `code` in Blender; the code calls result(obj) once to hand a
    JSON-able object back. Raises with Blender's output when the script fails."""
    script = tmp_path / "blender_script.py"
    script.write_text("import json, sys\n"
                      f"def result(obj):\n    print({MARKER!r} + json.dumps(obj), flush=True)\n"
                      + textwrap.dedent(code))
    proc = subprocess.run([BLENDER, "--background", "--factory-startup", "--python-exit-code", "1",
                           "--python", str(script)], capture_output=True, text=True, timeout=timeout)
    lines = [line for line in proc.stdout.splitlines() if line.startswith(MARKER)]
    if proc.returncode != 0 or not lines:
        raise AssertionError(f"Blender exited {proc.returncode}\n--- stdout\n{proc.stdout[-4000:]}\n"
                             f"--- stderr\n{proc.stderr[-4000:]}")
    return json.loads(lines[-1][len(MARKER):])
