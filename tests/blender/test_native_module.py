"""The compiled core loads inside Debian's Blender 3.4 (Python 3.11) from the
staged add-on folder and computes the same features as the CLI; when it is
missing or built for another Python, the add-on still imports and says why."""
import shutil

import numpy as np
import pytest

from blender_run import run_in_blender


def test_features_in_blender_equal_the_cli(cli, blender, tmp_path):
    from a2b_paths import ADDON_STAGE, ROOT

    example = ROOT / "examples" / "piano_phrase.flac"
    expected = tmp_path / "cli.npy"
    assert cli("features", example, "-o", expected).returncode == 0
    got = tmp_path / "blender.npy"
    info = blender(f"""
        import numpy as np
        import a2b_blender
        a2b_blender.register()
        from a2b_blender.core import native
        a2b = native.load()
        samples, rate = a2b.load_audio({str(example)!r})
        np.save({str(got)!r}, a2b.mfcc(samples, rate))
        result({{"problem": native.problem(), "python": native.running_python(),
                 "blender": bpy.app.version_string, "version": a2b.__version__}})
    """)
    assert info["problem"] is None
    assert info["python"] == "3.11"
    assert np.array_equal(np.load(got), np.load(expected))


@pytest.mark.parametrize("binary, words", [
    (None, "the native module _a2b is missing"),
    ("_a2b.cpython-310-x86_64-linux-gnu.so", "built for Python 3.10, this Blender runs Python 3.11"),
])
def test_addon_explains_a_missing_or_foreign_module(tmp_path, binary, words):
    from a2b_paths import ADDON_STAGE

    copy = tmp_path / "addons" / "a2b_blender"
    shutil.copytree(ADDON_STAGE, copy, ignore=shutil.ignore_patterns("_a2b*"))
    if binary:
        (copy / binary).write_bytes(b"\x7fELF not really")
    info = run_in_blender(f"""
        sys.path.insert(0, {str(copy.parent)!r})
        sys.modules.pop("a2b_blender", None)
        import a2b_blender
        a2b_blender.register()
        from a2b_blender.core import native
        result({{"problem": native.problem()}})
    """, tmp_path)
    assert info["problem"] is not None and words in info["problem"]
