"""The guides in docs/ cannot rot: every ```sh (or ```bash) block of a guide
runs, in the guide's order, in one temporary folder that looks like the
repository root (examples/, models/ and build/ linked in, build/ being the
build under test), with the build's `a2b` on PATH; each must exit 0, and the
files the guide says it makes must be there afterwards. A ```python block
whose first line is `# NAME.py` is written to NAME.py first, as the guide
tells the reader to. Blender's user folders point into the temporary folder,
so installing the add-on there leaves the machine's Blender alone. ```text
blocks (OpenPose on your own video) are not run."""
import os
import re
import subprocess

import pytest

from a2b_paths import BUILD, ROOT

BLOCK = re.compile(r"^```(sh|bash|python)\n(.*?)^```", re.MULTILINE | re.DOTALL)

# What each guide's blocks leave behind (folders end with /).
OUTPUTS = {
    "guide-cli.md": ["piano_phrase.glb", "violin.gltf", "violin_keypoints.npy", "features.npy", "features.npy.json",
                     "keypoints.npy", "openpose/", "piano.blend", "piano_unity.fbx", "piano.glb", "piano.png",
                     "violin.blend", "violin_unreal.fbx", "piano_bpy.blend", "piano_bpy.glb",
                     "baked/piano_phrase.glb", "piano_curves.glb", "violin_linear_twos.glb", "batch/monday.glb",
                     "batch/tuesday.glb"],
    "guide-training.md": ["takes/generated_1/take.json", "test-takes/phrase/take.json", "dataset/index.json",
                          "dataset/ingest_report.json", "test/index.json", "my_violin.safetensors",
                          "my_violin.curve.csv", "my_violin.curve.png", "eval/report.md", "eval/skeleton.mp4",
                          "mine.glb"],
    "guide-blender.md": ["blender-user/config/userpref.blend", "blender-user/scripts/addons/a2b_blender/",
                         "take_unity.fbx", "take.blend", "human.glb", "human_map.json"],
}


def blocks(guide):
    """[(language, text)] of the runnable blocks, in order."""
    found = [(lang, text) for lang, text in BLOCK.findall((ROOT / "docs" / guide).read_text())]
    return [(lang, text) for lang, text in found if lang != "python" or re.match(r"# [\w.-]+\.py\n", text)]


@pytest.mark.parametrize("guide", sorted(OUTPUTS))
def test_every_command_of_the_guide_runs(guide, tmp_path):
    runnable = blocks(guide)
    assert any(lang != "python" for lang, _ in runnable), f"docs/{guide} has no sh block"
    for name, target in (("examples", ROOT / "examples"), ("models", ROOT / "models"), ("build", BUILD)):
        (tmp_path / name).symlink_to(target)
    env = {**os.environ, "PATH": f"{BUILD}{os.pathsep}{os.environ['PATH']}",
           "BLENDER_USER_CONFIG": str(tmp_path / "blender-user" / "config"),
           "BLENDER_USER_SCRIPTS": str(tmp_path / "blender-user" / "scripts"),
           "BLENDER_USER_DATAFILES": str(tmp_path / "blender-user" / "datafiles")}
    for number, (lang, text) in enumerate(runnable, 1):
        if lang == "python":
            (tmp_path / text.split("\n", 1)[0][2:]).write_text(text)
            continue
        proc = subprocess.run(["bash", "-euo", "pipefail", "-c", text], cwd=tmp_path, env=env, capture_output=True,
                              text=True, timeout=900)
        assert proc.returncode == 0, (f"docs/{guide}, block {number} exited {proc.returncode}:\n{text}\n"
                                      f"--- stdout\n{proc.stdout[-3000:]}\n--- stderr\n{proc.stderr[-3000:]}")
    missing = [out for out in OUTPUTS[guide] if not (tmp_path / out).exists()
               or (out.endswith("/") and not any((tmp_path / out).iterdir()))]
    assert not missing, f"docs/{guide} promised {missing}"


def test_the_cli_guide_shows_a_failure_as_one_line(tmp_path):
    """The guide's failure example prints what it says it prints."""
    text = (ROOT / "docs" / "guide-cli.md").read_text()
    assert "# a2b: error: no_such_take.flac: no such file" in text
    proc = subprocess.run([str(BUILD / "a2b"), "bake", "no_such_take.flac", "--instrument", "piano", "-o", "x.glb"],
                          cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 1 and proc.stderr.strip() == "a2b: error: no_such_take.flac: no such file"
