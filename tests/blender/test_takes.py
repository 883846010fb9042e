"""Takes, in every Blender of the matrix (issue 16): re-baking another
recording onto the same armature leaves one recording playing (the earlier
take's sound strip muted; option: kept playing); with Take Strips each take
is an NLA track named after it, the earlier takes' tracks muted."""
import subprocess
import textwrap

import pytest

from test_bake_addon import FPS, SETUP, inputs  # noqa: F401  (the fixture is used by name)


@pytest.fixture(scope="module")
def second_take(tmp_path_factory, inputs):  # noqa: F811
    path = tmp_path_factory.mktemp("takes") / "take two.flac"
    subprocess.run(["sox", inputs["audio"], str(path), "trim", "2", "10"], check=True)
    return str(path)


def test_a_rebake_plays_one_recording_and_takes_get_nla_tracks(blender, inputs, second_take):  # noqa: F811
    info = blender(SETUP.format(fps=FPS, **inputs) + textwrap.dedent(f"""
        from a2b_blender.scene.sound import strips
        bpy.ops.a2b.add_performer()
        arm = settings.target
        settings.take_strips = True
        first = call(bpy.ops.a2b.bake_performance)
        settings.audio_path = {second_take!r}
        second = call(bpy.ops.a2b.bake_performance)
        sounds = sorted((s.name, s.mute) for s in strips(scene))
        tracks = [(t.name, t.mute, [s.action.name for s in t.strips]) for t in arm.animation_data.nla_tracks]
        active = arm.animation_data.action.name
        settings.earlier_takes = "KEEP"
        settings.take_strips = False
        settings.audio_path = {inputs["audio"]!r}
        settings.start_frame = 600
        third = call(bpy.ops.a2b.bake_performance)
        kept = sorted((s.name, s.mute) for s in strips(scene))
        result({{"outcomes": [first, second, third], "sounds": sounds, "tracks": tracks, "active": active,
                 "kept": kept, "tracks_after": len(arm.animation_data.nla_tracks)}})
    """))
    assert all(o[0] == ["FINISHED"] for o in info["outcomes"]), info["outcomes"]
    # One recording heard: the first take's strip is muted, the second's plays.
    assert info["sounds"] == [["take twenty", True], ["take two", False]], info["sounds"]
    assert info["tracks"] == [["take twenty", True, ["take twenty"]], ["take two", False, ["take two"]]], info["tracks"]
    assert info["active"] == "take two"
    # Earlier takes kept playing: nothing more is muted, no NLA track without Take Strips.
    assert [m for _, m in info["kept"]].count(False) == 2, info["kept"]
    assert info["tracks_after"] == 2
