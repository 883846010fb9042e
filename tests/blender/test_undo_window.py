"""One undo step removes a successful bake (issue 7, part 4), in Debian's
Blender 3.4 with a window on a virtual screen (xvfb-run), where an animator
presses Ctrl+Z and the undo system runs from startup (in --background it
must first be initialised with ed.undo_push(): test_bake_transaction.py
tests undo that way in every runner). After Bake Performance, one
ed.undo gives back exactly the scene before the bake (scene_state.py: the
performer is still there, no new action, strip or sound, the frame range as
it was), and ed.redo brings the bake back."""
import json
import pathlib
import shutil
import subprocess
import sys

import pytest

from a2b_paths import ADDON_STAGE, ROOT

HERE = pathlib.Path(__file__).resolve().parent
MARKER = "A2B-UNDO-RESULT:"


def test_one_undo_step_removes_a_bake(a2b_module, tmp_path):
    missing = [t for t in ("blender", "xvfb-run", "xauth") if shutil.which(t) is None]
    assert not missing, f"missing {missing}: scripts/dev test installs them"
    sys.path.insert(0, str(ROOT / "tests" / "python"))
    from model_tools import write_random_model

    model = write_random_model(tmp_path / "tiny.safetensors", a2b_module, seed=3, hidden=16, k=5)
    audio = tmp_path / "take.wav"
    subprocess.run(["sox", str(ROOT / "examples" / "piano_phrase.flac"), str(audio), "trim", "0", "4"], check=True)
    driver = tmp_path / "undo_driver.py"
    driver.write_text((HERE / "scene_state.py").read_text() + "\n" + (HERE / "undo_driver.py").read_text())
    args = {"addon_parent": str(ADDON_STAGE.parent), "audio": str(audio), "model": str(model)}
    command = ["xvfb-run", "-a", "-s", "-screen 0 1280x720x24", shutil.which("blender"), "--factory-startup",
               "--window-geometry", "0", "0", "1280", "720", "--python-exit-code", "1", "--python", str(driver),
               "--", json.dumps(args)]
    proc = subprocess.run(command, capture_output=True, text=True, timeout=600, cwd=str(tmp_path))
    lines = [line for line in proc.stdout.splitlines() if line.startswith(MARKER)]
    assert lines, f"the session did not finish:\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}"
    info = json.loads(lines[-1][len(MARKER):])

    sys.path.insert(0, str(HERE))
    from scene_state import state_difference

    assert info["add_performer"] == ["FINISHED"] and info["bake"] == ["FINISHED"]
    assert state_difference(info["before"], info["baked"]) is not None, "the bake changed the scene"
    assert "take" in info["baked"]["actions"] and "take" not in info["before"]["actions"]
    assert info["undo"] == ["FINISHED"]
    assert state_difference(info["before"], info["undone"]) is None, \
        f"one undo left {state_difference(info['before'], info['undone'])}"
    assert "violinist" in info["undone"]["objects"], "one step: the performer added before the bake stays"
    assert info["redo"] == ["FINISHED"]
    assert state_difference(info["baked"], info["redone"]) is None
