"""Runs inside Blender's own window (not --background), started by
ui_window.py: it works the add-on as an animator would and hands back what
it saw. Blender calls the steps from bpy.app.timers once the window is up;
each step runs after the UI has redrawn, so panels draw between steps.

Steps: enable the add-on from the staged folder, open the sidebar, turn its
tabs with the mouse wheel (simulated events) until the a2b panel draws (the
sidebar keeps Blender's default width), take a screenshot of the empty scene, read
the poll refusals of the disabled buttons (for the file and the strip
source), add a performer and bake through the add-on's operators, pose the
middle frame, frame the performer, take the final screenshot, measure every
text of the panels against the sidebar's width (panel_fit.py), quit.

The arguments are one JSON object after `--`: addon_parent, audio,
instrument, model ('' for the shipped one), before_png, after_png.
"""
import json
import pathlib
import sys
import traceback

import bpy

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import panel_fit  # noqa: E402

ARGS = json.loads(sys.argv[sys.argv.index("--") + 1])
MARKER = "A2B-UI-RESULT:"
PANELS = ("A2B_PT_main", "A2B_PT_source", "A2B_PT_performer", "A2B_PT_bake", "A2B_PT_export")
MAX_TAB_TURNS = 8
# Measured for fit: every a2b panel but the Bone Map list, whose labels are the a2b bone names.
FIT_PANELS = ("A2B_PT_main", "A2B_PT_source", "A2B_PT_performer", "A2B_PT_bake", "A2B_PT_curves", "A2B_PT_takes",
              "A2B_PT_export")

drawn = set()  # the a2b panels whose draw() has run
tab_turns = 0
result = {"panels_drawn": [], "poll_messages": {}, "operators": {}}

# Read before the window opens: the splash screen would take the input.
bpy.context.preferences.view.show_splash = False


def view3d():
    window = bpy.context.window_manager.windows[0]
    area = next(a for a in window.screen.areas if a.type == "VIEW_3D")
    regions = {r.type: r for r in area.regions}
    return window, area, regions["WINDOW"], regions["UI"]


def override():
    window, area, main, _ = view3d()
    return bpy.context.temp_override(window=window, area=area, region=main)


def call(operator):
    """Runs an operator as the 3D view's button would; returns its result or the
    refusal's message (RuntimeError carries the poll message)."""
    with override():
        try:
            return sorted(operator())
        except RuntimeError as error:
            return str(error)


def screenshot(path):
    window, area, _, _ = view3d()
    with bpy.context.temp_override(window=window, area=area):
        bpy.ops.screen.screenshot(filepath=path)


def enable_addon():
    import addon_utils

    def fail(error):
        raise error

    sys.path.insert(0, ARGS["addon_parent"])
    addon_utils.enable("a2b_blender", default_set=True, handle_error=fail)
    for name in PANELS:
        getattr(bpy.types, name).append(lambda panel, context, name=name: drawn.add(name))
    cube = bpy.data.objects.get("Cube")  # the factory scene's cube would stand in the performer's place
    if cube is not None:
        bpy.data.objects.remove(cube)
    view3d()[1].spaces.active.show_region_ui = True
    return turn_tabs


def turn_tabs():
    """One wheel step over the sidebar's tab strip per redraw, until the a2b tab is shown
    (Blender 3.4 has no Region.active_panel_category to set it)."""
    global tab_turns
    if "A2B_PT_main" in drawn:
        result["tab_turns"] = tab_turns
        return shoot_empty_scene
    if tab_turns == MAX_TAB_TURNS:
        raise RuntimeError(f"the a2b tab did not show after {MAX_TAB_TURNS} turns of the sidebar's tabs")
    tab_turns += 1
    window, _, _, sidebar = view3d()
    x, y = sidebar.x + sidebar.width - 8, sidebar.y + sidebar.height // 2  # the tabs run down the right edge
    window.event_simulate(type="MOUSEMOVE", value="NOTHING", x=x, y=y)
    window.event_simulate(type="WHEELDOWNMOUSE", value="PRESS", x=x, y=y)
    return turn_tabs


def shoot_empty_scene():
    result["sidebar_width"] = view3d()[3].width
    screenshot(ARGS["before_png"])
    result["poll_messages"]["bake_without_audio"] = call(bpy.ops.a2b.bake_performance)
    result["poll_messages"]["export_before_bake"] = call(bpy.ops.a2b.export_clip)
    bpy.context.scene.a2b.source = "STRIP"  # the Source panel's other branch draws before the next step
    return back_to_file_source


def back_to_file_source():
    result["poll_messages"]["bake_without_strip"] = call(bpy.ops.a2b.bake_performance)
    bpy.context.scene.a2b.source = "FILE"
    return add_and_bake


def add_and_bake():
    settings = bpy.context.scene.a2b
    settings.instrument = ARGS["instrument"]
    settings.audio_path = ARGS["audio"]
    settings.model_path = ARGS["model"]
    result["operators"]["add_performer"] = call(bpy.ops.a2b.add_performer)
    result["operators"]["bake_performance"] = call(bpy.ops.a2b.bake_performance)
    scene = bpy.context.scene
    armature = settings.target
    result["action"] = armature.animation_data.action.name if armature and armature.animation_data else None
    result["frames"] = [scene.frame_start, scene.frame_end]
    scene.frame_set((scene.frame_start + scene.frame_end) // 2)
    frame_performer(armature)
    return shoot_performer


def frame_performer(armature):
    """Frames the performer and its props in the 3D view and the clip in the timeline, then deselects."""
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj == armature or obj.parent == armature)
    bpy.context.view_layer.objects.active = armature
    with override():
        bpy.ops.view3d.view_selected()
    window = view3d()[0]
    timeline = next(a for a in window.screen.areas if a.type == "DOPESHEET_EDITOR")
    with bpy.context.temp_override(window=window, area=timeline,
                                   region=next(r for r in timeline.regions if r.type == "WINDOW")):
        bpy.ops.action.view_all()
    for obj in bpy.context.view_layer.objects:
        obj.select_set(False)


def measure_fit(sidebar):
    """Every text of the panels against the sidebar's width, with either source's branch drawn."""
    settings = bpy.context.scene.a2b
    classes = [getattr(bpy.types, name) for name in FIT_PANELS]
    cut, measured = [], 0
    window, area, _, _ = view3d()
    for source in ("FILE", "STRIP"):
        settings.source = source
        with bpy.context.temp_override(window=window, area=area, region=sidebar):  # the panels' own context
            found, count, width = panel_fit.check_panels(bpy.context, sidebar, classes)
        cut += [c for c in found if c not in cut]
        measured += count
    settings.source = "FILE"
    result["fit"] = {"cut": cut, "texts": measured, "panel_width": width}


def shoot_performer():
    screenshot(ARGS["after_png"])
    _, _, main, sidebar = view3d()
    measure_fit(sidebar)
    result["regions"] = {r.type: [r.x, r.y, r.width, r.height] for r in (main, sidebar)}
    result["panels_drawn"] = sorted(drawn)
    settings = bpy.types.Scene.bl_rna.properties["a2b"].fixed_type
    result["undescribed"] = undescribed(settings) + undescribed(bpy.context.preferences.addons["a2b_blender"]
                                                                .preferences.bl_rna)
    result["operators_undescribed"] = [op for op in ("add_performer", "bake_performance", "export_clip")
                                       if not getattr(bpy.ops.a2b, op).get_rna_type().description]
    print(MARKER + json.dumps(result), flush=True)
    bpy.ops.wm.quit_blender()
    return None


def undescribed(rna):
    """Properties (and enum items) without a tooltip."""
    missing = []
    for prop in rna.properties:
        if prop.identifier in ("rna_type", "name", "bl_idname"):
            continue  # Blender's own
        if not prop.description:
            missing.append(f"{rna.identifier}.{prop.identifier}")
        for item in getattr(prop, "enum_items", ()):
            if not item.description:
                missing.append(f"{rna.identifier}.{prop.identifier}['{item.identifier}']")
    return missing


def run(step):
    """Runs `step`, then schedules the step it returns; any error quits Blender with its traceback."""
    def tick():
        try:
            following = step()
        except Exception:
            traceback.print_exc()
            print("A2B-UI-FAILED", flush=True)
            bpy.ops.wm.quit_blender()
            return None
        if following is not None:
            run(following)
        return None

    bpy.app.timers.register(tick, first_interval=0.5)


run(enable_addon)
