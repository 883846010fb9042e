"""Batches, in every Blender of the matrix (issue 16): Bake Every Sound Strip
makes one take (the armature's Action, and the violin's and bow's) per sound
strip of the Sequencer, each the length of its strip, none of them muted
(they play one after another); headless.py
given a folder bakes every recording in it, one take each, into one .blend."""
import subprocess
import textwrap

import pytest

from blender_run import RUNNERS, run_in_blender
from test_bake_addon import FPS, SETUP, inputs  # noqa: F401  (the fixture is used by name)
from test_headless import headless_command, tiny_model  # noqa: F401


@pytest.fixture(scope="module")
def three_takes(tmp_path_factory, inputs):  # noqa: F811
    folder = tmp_path_factory.mktemp("batch")
    for n, (start, length) in enumerate([(0, 4), (4, 3), (9, 5)], 1):
        subprocess.run(["sox", inputs["audio"], str(folder / f"take {n}.flac"), "trim", str(start), str(length)],
                       check=True)
    (folder / "notes.txt").write_text("not a recording")
    return folder


def test_bake_every_sound_strip(blender, inputs, three_takes):  # noqa: F811
    info = blender(SETUP.format(fps=FPS, **inputs) + textwrap.dedent(f"""
        from a2b_blender.scene.sound import strips
        bpy.ops.a2b.add_performer()
        arm = settings.target
        scene.sequence_editor_create()
        for n, frame in ((1, 1), (2, 200), (3, 400)):
            strips(scene).new_sound(f"take {{n}}", {str(three_takes)!r} + f"/take {{n}}.flac", n, frame)
        outcome = call(bpy.ops.a2b.bake_all_strips)
        takes = sorted((a.name, round(a.frame_range[1] - a.frame_range[0]) + 1) for a in bpy.data.actions)
        result({{"outcome": outcome, "takes": takes, "muted": sorted(s.name for s in strips(scene) if s.mute),
                 "strips": len(strips(scene)), "source": settings.source}})
    """))
    assert info["outcome"][0] == ["FINISHED"], info["outcome"]
    # Each take: the armature's Action and the violin's and bow's (scene/props.py), the strip's length.
    assert info["takes"] == [[f"take {n}{prop}", seconds * FPS] for n, seconds in ((1, 4), (2, 3), (3, 5))
                             for prop in ("", " bow", " violin")], info["takes"]
    assert info["muted"] == [] and info["strips"] == 3 and info["source"] == "FILE"


@pytest.mark.parametrize("runner", RUNNERS)
def test_headless_bakes_every_recording_of_a_folder(runner, tmp_path, tiny_model, three_takes):  # noqa: F811
    out = tmp_path / "takes.blend"
    proc = subprocess.run(headless_command(runner, "--audio", three_takes, "--instrument", "piano", "--model",
                                           tiny_model, "--out", out, "--take-strips"),
                          capture_output=True, text=True, timeout=900, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert [line.split(":")[1].strip() for line in proc.stdout.splitlines() if line.startswith("a2b: take ")] == [
        "take 1 of 3", "take 2 of 3", "take 3 of 3"], proc.stdout
    info = run_in_blender(textwrap.dedent(f"""
        bpy.ops.wm.open_mainfile(filepath={str(out)!r})
        arm = next(o for o in bpy.data.objects if o.type == "ARMATURE")
        result({{"actions": sorted(a.name for a in bpy.data.actions),
                 "tracks": [(t.name, t.mute) for t in arm.animation_data.nla_tracks]}})
    """), tmp_path, runner=runner)
    assert info["actions"] == ["take 1", "take 2", "take 3"], info
    # All three start at the start frame: only the last one plays.
    assert info["tracks"] == [["take 1", True], ["take 2", True], ["take 3", False]], info
    refused = subprocess.run(headless_command(runner, "--audio", three_takes, "--instrument", "piano", "--model",
                                              tiny_model, "--out", tmp_path / "x.blend", "--glb", tmp_path / "x.glb"),
                             capture_output=True, text=True, timeout=900, cwd=tmp_path)
    assert refused.returncode == 1 and "3 recordings make 3 takes" in refused.stderr, refused.stderr[-2000:]
    assert not (tmp_path / "x.blend").exists()
