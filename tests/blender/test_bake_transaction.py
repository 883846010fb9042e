"""A bake changes the scene only when it has fully succeeded (issue 7,
part 4), and Blender's memory stays flat over many bakes (part 3).

- A failed bake leaves the scene exactly as it was (tests/blender/
  scene_state.py compares objects, constraints, animation data, NLA, every
  action's keys, rotation modes, sounds, strips, frame range): a recording
  with a NaN 12 s in (the header is fine; the decode fails mid-way), a key
  write that fails after 30 channels, and a sound strip that cannot be added
  after the action was assigned (the last step of a bake).
- A silent recording and one whose channels cancel in the mix bake, and the
  operator reports each warning (Blender prints reports on stdout in
  background mode).
- 200 consecutive bakes of a 2-second clip in one Blender session: with
  each bake's action, sound strip and sound deleted before the next, as a
  user re-baking would, RSS read after bakes 20 and 200 may grow by at most
  40 kB per bake between them; with every bake kept (data the user asked
  for: about 0.4 MB of keys per bake), all 200 succeed, share one sound
  strip and grow by less than 1 MB per bake.

The add-on's operator runs synchronously (execute, no modal): Blender
offers no cancel button during it, so "cancelled" means failed, or a
KeyboardInterrupt (Ctrl+C in a background Blender's console), which apply()
handles like any failure.

- One undo step removes a successful bake, in every runner: --background
  starts without an undo system ("Undo disabled at startup in
  background-mode"), which bpy.ops.ed.undo_push() initialises, and an
  operator called from Python pushes its undo step only when given the
  positional `undo` argument, as a button press does. test_undo_window.py
  does the same in Blender 3.4 with a window, where nothing needs
  initialising."""
import pathlib
import subprocess
import textwrap
import wave

import numpy as np
import pytest

from a2b_paths import ROOT
from blender_run import PREAMBLE, RUNNERS, command, run_in_blender

HERE = pathlib.Path(__file__).resolve().parent
STATE = (HERE / "scene_state.py").read_text()
BAKES = 200
GROWTH_PER_BAKE_LIMIT = 40 * 1024  # bytes, each bake deleted before the next
KEPT_GROWTH_PER_BAKE_LIMIT = 1 << 20  # bytes, every bake kept (its action's keys)


@pytest.fixture(scope="module")
def inputs(tmp_path_factory, a2b_module):
    import sys

    sys.path.insert(0, str(ROOT / "tests" / "python"))
    from model_tools import write_random_model

    folder = tmp_path_factory.mktemp("transaction")
    model = write_random_model(folder / "tiny.safetensors", a2b_module, seed=3, hidden=16, k=5)
    take = folder / "take.wav"
    subprocess.run(["sox", str(ROOT / "examples" / "piano_phrase.flac"), "-r", "44100", "-c", "1", str(take)],
                   check=True)
    short = folder / "short.wav"
    subprocess.run(["sox", str(take), str(short), "trim", "0", "2"], check=True)
    # 32-bit float WAV whose sample at 12 s is NaN: probe and header pass, the decode fails there.
    x = (0.2 * np.sin(2 * np.pi * 440 * np.arange(44100 * 20) / 44100)).astype("<f4")
    x[44100 * 12] = np.nan
    nan = folder / "nan midway.wav"
    data = x.tobytes()
    import struct

    header = (b"RIFF" + struct.pack("<I", 36 + len(data)) + b"WAVEfmt " +
              struct.pack("<IHHIIHH", 16, 3, 1, 44100, 44100 * 4, 4, 32) + b"data" + struct.pack("<I", len(data)))
    nan.write_bytes(header + data)
    return {"model": str(model), "audio": str(take), "short": str(short), "nan": str(nan)}


SETUP = """
import a2b_blender
a2b_blender.register()
from a2b_blender.scene import sound
scene = bpy.context.scene
scene.render.fps = 24
settings = scene.a2b
settings.instrument = "violin"
settings.model_path = {model!r}
settings.audio_path = {audio!r}
settings.start_frame = 1

def call(op):
    try:
        return [sorted(op()), None]
    except RuntimeError as error:
        return [["CANCELLED"], str(error).strip()]
"""


def setup_code(**inputs):
    return STATE + SETUP.format(**inputs)


@pytest.mark.parametrize("runner", RUNNERS)
def test_a_failed_bake_leaves_the_scene_exactly_as_it_was(runner, inputs, tmp_path):
    code = setup_code(**inputs) + textwrap.dedent(f"""
        bpy.ops.a2b.add_performer()
        arm = settings.target
        # What a user has: a keyed action, an NLA track with a strip, a bone in Euler mode,
        # their own sound strip, a frame range and a current frame of their own.
        arm.animation_data_create()
        bone = arm.pose.bones["hand.L"]
        bone.rotation_mode = "XYZ"
        bone.rotation_euler = (0.3, 0.0, 0.1)
        bone.keyframe_insert("rotation_euler", frame=5)
        mine = arm.animation_data.action
        track = arm.animation_data.nla_tracks.new()
        track.name = "user track"
        track.strips.new("user strip", 1, bpy.data.actions.new("user take"))
        sound.add_sound_strip(scene, "user sound", {inputs['short']!r}, 3)
        scene.frame_start, scene.frame_end, scene.frame_current = 10, 50, 17

        from a2b_blender.anim import keys
        real_add_channel, real_add_strip = keys.ActionWriter.add_channel, sound.add_sound_strip
        calls = [0]
        def failing_add_channel(self, *args, **kwargs):
            calls[0] += 1
            if calls[0] > 30:
                raise MemoryError("simulated: no memory for the 31st channel")
            return real_add_channel(self, *args, **kwargs)
        def failing_add_strip(*args, **kwargs):
            raise RuntimeError("simulated: the sound strip cannot be added")

        outcomes, differences = {{}}, {{}}
        def attempt(case):
            before = scene_state()
            outcomes[case] = call(bpy.ops.a2b.bake_performance)
            differences[case] = state_difference(before, scene_state())

        settings.audio_path = {inputs['nan']!r}
        attempt("nan_midway")
        settings.audio_path = {inputs['audio']!r}
        keys.ActionWriter.add_channel = failing_add_channel
        attempt("write_fails")
        keys.ActionWriter.add_channel = real_add_channel
        sound.add_sound_strip = failing_add_strip
        attempt("strip_fails")
        sound.add_sound_strip = real_add_strip
        before = scene_state()
        outcomes["succeeds"] = call(bpy.ops.a2b.bake_performance)
        differences["succeeds"] = state_difference(before, scene_state())
        result({{"outcomes": outcomes, "differences": differences, "channel_calls": calls[0],
                 "actions": sorted(a.name for a in bpy.data.actions)}})
    """)
    info = run_in_blender(code, tmp_path, runner=runner)
    outcomes, differences = info["outcomes"], info["differences"]
    assert outcomes["nan_midway"][0] == ["CANCELLED"]
    assert "nan midway.wav: contains a non-finite sample (NaN or Inf) at 12.000 s" in outcomes["nan_midway"][1]
    assert outcomes["write_fails"][0] == ["CANCELLED"] and "no memory for the 31st channel" in outcomes["write_fails"][1]
    assert info["channel_calls"] > 30, "the key writing failed mid-way, as intended"
    assert outcomes["strip_fails"][0] == ["CANCELLED"] and "cannot be added" in outcomes["strip_fails"][1]
    for case in ("nan_midway", "write_fails", "strip_fails"):
        assert len(outcomes[case][1].splitlines()) == 1, outcomes[case]
        assert differences[case] is None, f"{case}: the scene changed at {differences[case]}"
    assert outcomes["succeeds"][0] == ["FINISHED"] and differences["succeeds"] is not None
    assert "take" in info["actions"] and "take.001" not in info["actions"], info["actions"]


@pytest.mark.parametrize("runner", RUNNERS)
def test_one_undo_step_removes_a_bake(runner, inputs, tmp_path):
    code = setup_code(**inputs) + textwrap.dedent("""
        bpy.ops.ed.undo_push(message="start")  # initialises the undo system in background mode
        bpy.ops.a2b.add_performer("EXEC_DEFAULT", True)
        before = scene_state()
        outcome = sorted(bpy.ops.a2b.bake_performance("EXEC_DEFAULT", True))
        baked = scene_state()
        undo = sorted(bpy.ops.ed.undo())
        undone = scene_state()
        result({"outcome": outcome, "undo": undo, "baked": state_difference(before, baked),
                "undone": state_difference(before, undone), "performer": "violinist" in undone["objects"]})
    """)
    info = run_in_blender(code, tmp_path, runner=runner)
    assert info["outcome"] == ["FINISHED"] and info["undo"] == ["FINISHED"]
    assert info["baked"] is not None, "the bake changed the scene"
    assert info["undone"] is None, f"one undo left {info['undone']}"
    assert info["performer"], "one step only: the performer added before the bake stays"


def test_silence_and_phase_opposition_are_reported_as_warnings(inputs, tmp_path):
    """The audio's warnings reach the animator: the bake succeeds and the
    operator reports each one as a WARNING (the status bar and Info log)."""
    rate = 44100
    x = (0.5 * np.sin(2 * np.pi * 330 * np.arange(rate * 2) / rate))
    for name, channels in (("silence", [np.zeros_like(x)]), ("opposed", [x, -0.99 * x])):
        with wave.open(str(tmp_path / f"{name}.wav"), "wb") as w:
            w.setnchannels(len(channels))
            w.setsampwidth(2)
            w.setframerate(rate)
            w.writeframes((np.stack(channels, 1) * 32767).astype("<i2").tobytes())
    code = setup_code(**inputs) + textwrap.dedent(f"""
        bpy.ops.a2b.add_performer()
        for name in ("silence", "opposed"):
            settings.audio_path = {str(tmp_path)!r} + f"/{{name}}.wav"
            print(f"A2B-BAKE {{name}}", call(bpy.ops.a2b.bake_performance)[0], flush=True)
    """)
    # Blender prints an operator's reports on stdout in background mode ("Warning: …"), as
    # its Info editor lists them in a window.
    script = tmp_path / "warnings.py"
    script.write_text(PREAMBLE + code)
    out = subprocess.run(command("blender-3.4", script), capture_output=True, text=True, timeout=600).stdout
    for name, words in (("silence", "is silent (RMS below -100 dBFS)"),
                        ("opposed", "the channels cancel when mixed to mono")):
        assert f"A2B-BAKE {name} ['FINISHED']" in out, out[-3000:]
        warnings = [line for line in out.splitlines() if line.startswith("Warning: ") and words in line]
        assert len(warnings) == 1 and warnings[0].startswith(f"Warning: {tmp_path / name}.wav: "), out[-3000:]


def rss_bytes():
    return "int(open('/proc/self/status').read().split('VmRSS:')[1].split()[0]) * 1024"


@pytest.mark.parametrize("delete", [True, False], ids=["deleting_each_bake", "keeping_every_bake"])
def test_two_hundred_bakes_in_one_session_keep_memory_flat(inputs, tmp_path, delete):
    """Deleting each bake's action, strip and sound, RSS stays flat. Keeping
    them all, the 200 bakes still succeed, re-use the one sound strip (the
    recording never plays twice) and grow by the actions' keys only."""
    code = setup_code(**{**inputs, "audio": inputs["short"]}) + textwrap.dedent(f"""
        import gc
        bpy.ops.a2b.add_performer()
        arm = settings.target
        rss, failures = {{}}, []
        for bake in range(1, {BAKES} + 1):
            outcome = call(bpy.ops.a2b.bake_performance)
            if outcome[0] != ["FINISHED"]:
                failures.append((bake, outcome))
                break
            if {delete}:  # as a user re-baking: the last bake's actions (the props' too), sound strip and sound go
                from a2b_blender.scene.props import prop_actions
                for action in [arm.animation_data.action] + prop_actions(arm):
                    bpy.data.actions.remove(action)
                for strip in list(sound.strips(scene)):
                    sound.strips(scene).remove(strip)
                for s in list(bpy.data.sounds):
                    bpy.data.sounds.remove(s)
            if bake in (1, 20, 50, 100, 150, 200):
                gc.collect()
                rss[bake] = {rss_bytes()}
        result({{"rss": rss, "failures": failures, "actions": len(bpy.data.actions), "frames": scene.frame_end,
                 "strips": len(sound.strips(scene)) if sound.strips(scene) is not None else 0}})
    """)
    info = run_in_blender(code, tmp_path, runner="blender-3.4", timeout=1200)
    assert info["failures"] == []
    rss = {int(k): v for k, v in info["rss"].items()}
    print("RSS after bake " + ", ".join(f"{k}: {v / 2**20:.1f} MiB" for k, v in sorted(rss.items())))
    growth = (rss[BAKES] - rss[20]) / (BAKES - 20)
    print(f"growth from bake 20 to {BAKES}: {growth / 1024:.1f} kB per bake")
    assert info["frames"] == 48
    if delete:
        assert info["actions"] == 0 and info["strips"] == 0
        assert growth < GROWTH_PER_BAKE_LIMIT, f"{growth / 1024:.1f} kB per bake"
    else:
        assert info["actions"] == 3 * BAKES and info["strips"] == 1  # the armature's, the violin's, the bow's
        # 180 + 14 F-curves × 48 keys per bake, stored by Blender: about 0.45 MB.
        assert growth < KEPT_GROWTH_PER_BAKE_LIMIT, f"{growth / 1024:.1f} kB per bake"
