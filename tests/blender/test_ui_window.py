"""The add-on as an animator sees it: Debian's Blender 3.4 in a real window on
a virtual screen (ui_window.py, ui_driver.py). The add-on is enabled from the
staged folder, the sidebar's tabs are turned with the mouse wheel to "a2b",
a violinist is added and a recording baked through the add-on's operators,
and the whole window is captured with bpy.ops.screen.screenshot, the sidebar
at Blender's default width. It fails if a text of the panels would be cut at
that width (panel_fit.py), if
a panel's draw() fails (Blender prints it to the console), if a sub-panel did
not draw, if a property or operator has no tooltip, if a disabled button does
not say why, or if the performer does not show in the viewport. The
screenshot is kept in tests/artifacts/."""
import shutil

import numpy as np

from a2b_paths import ADDON_STAGE, ARTIFACTS, CLI
from ui_window import SCREEN, missing_tools, read_rgb, run_ui_session, synth_violin_phrase

PANELS = ["A2B_PT_bake", "A2B_PT_export", "A2B_PT_main", "A2B_PT_performer", "A2B_PT_source"]


def viewport_pixels(image, regions):
    """The part of the 3D view that the sidebar does not cover (region rectangles are
    in window coordinates, y up; the image's rows run down)."""
    x, y, width, height = regions["WINDOW"]
    sidebar_x = regions["UI"][0]
    top = SCREEN[1] - (y + height)
    return image[top:top + height, x:sidebar_x]


def test_add_performer_and_bake_in_a_real_window(tmp_path):
    assert not missing_tools(), f"missing {missing_tools()}: scripts/dev test installs them"
    audio = synth_violin_phrase(CLI, tmp_path)
    session = run_ui_session(tmp_path, ADDON_STAGE.parent, audio, "violin")
    assert not session.draw_errors(), "\n".join(session.draw_errors()) + "\n--- Blender's output\n" + session.output[-6000:]
    info = session.result
    assert info is not None, "the UI session did not finish:\n" + session.output[-6000:]

    assert info["panels_drawn"] == PANELS
    assert info["operators"] == {"add_performer": ["FINISHED"], "bake_performance": ["FINISHED"]}
    assert info["action"] == "violin_phrase"
    assert info["frames"][0] == 1 and info["frames"][1] > 24 * 10, info["frames"]
    messages = info["poll_messages"]
    assert messages["bake_without_audio"].endswith("Choose an audio file under Source"), messages
    assert "Select a sound strip in the Sequencer" in messages["bake_without_strip"], messages
    assert "Bake a performance first" in messages["export_before_bake"], messages
    assert info["undescribed"] == [], "properties without a tooltip"
    # Every text fits the sidebar at Blender's default width (panel_fit.py measures them with blf).
    fit = info["fit"]
    print(f"sidebar {info['sidebar_width']} px (panels {fit['panel_width']:.0f} px): {fit['texts']} texts measured, "
          f"cut: {fit['cut']}")
    assert fit["texts"] > 40, fit
    assert fit["cut"] == [], "\n".join(f"{panel}: '{text}' needs {need} px, has {have} px"
                                       for panel, text, need, have in fit["cut"])
    assert info["operators_undescribed"] == [], "operators without a tooltip"

    after = read_rgb(session.after)
    assert after.shape == (SCREEN[1], SCREEN[0], 3)
    assert after.std() > 20, f"the screenshot is nearly uniform (standard deviation {after.std():.1f})"
    # The performer shows: the viewport differs from the one taken before it was added.
    before = read_rgb(session.before)
    changed = np.abs(viewport_pixels(after, info["regions"]).astype(int)
                     - viewport_pixels(before, info["regions"]).astype(int)).sum(axis=2) > 60
    assert changed.mean() > 0.03, f"only {changed.mean():.1%} of the viewport changed with the performer in it"
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(session.after, ARTIFACTS / "ui_window_blender-3.4.png")
