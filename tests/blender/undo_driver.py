"""Runs inside Debian's Blender with a window (xvfb-run, not --background,
where the undo system is off until ed.undo_push() initialises it), started
by test_undo_window.py. From bpy.app.timers, once the window is up: enable
the add-on, add a performer, bake through the operator as the Bake button
does (with its undo push), then undo once and redo once; hand back the scene's state
(scene_state.py, prepended by the test) at each point and quit.

The argument after `--` is one JSON object: addon_parent, audio, model."""
import json
import sys
import traceback

import bpy

ARGS = json.loads(sys.argv[sys.argv.index("--") + 1])
MARKER = "A2B-UNDO-RESULT:"
bpy.context.preferences.view.show_splash = False
out = {}


def override():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return bpy.context.temp_override(window=window, area=area, region=region)


def call(operator, undo_step=False):
    """Runs an operator in the 3D view. A button press pushes an undo step for
    an operator with 'UNDO' in bl_options; from Python that takes the
    positional `undo` argument (bpy.ops.x.y(execution_context, undo))."""
    with override():
        return sorted(operator("EXEC_DEFAULT", True) if undo_step else operator())


def enable_and_add_performer():
    sys.path.insert(0, ARGS["addon_parent"])
    import a2b_blender

    a2b_blender.register()
    settings = bpy.context.scene.a2b
    settings.instrument = "violin"
    settings.audio_path = ARGS["audio"]
    settings.model_path = ARGS["model"]
    out["add_performer"] = call(bpy.ops.a2b.add_performer, undo_step=True)
    return bake


def bake():
    out["before"] = scene_state()  # noqa: F821  (scene_state.py is prepended)
    out["bake"] = call(bpy.ops.a2b.bake_performance, undo_step=True)
    out["baked"] = scene_state()  # noqa: F821
    return undo


def undo():
    out["undo"] = call(bpy.ops.ed.undo)
    out["undone"] = scene_state()  # noqa: F821
    return redo


def redo():
    out["redo"] = call(bpy.ops.ed.redo)
    out["redone"] = scene_state()  # noqa: F821
    print(MARKER + json.dumps(out), flush=True)
    bpy.ops.wm.quit_blender()
    return None


step = enable_and_add_performer


def tick():
    global step
    try:
        step = step()
    except Exception:
        traceback.print_exc()
        print("A2B-UNDO-FAILED", flush=True)
        bpy.ops.wm.quit_blender()
        return None
    return 0.3 if step is not None else None


bpy.app.timers.register(tick, first_interval=1.0)
