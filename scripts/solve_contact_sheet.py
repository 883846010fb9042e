"""Contact sheets of a solved clip (a GLB written by `a2b solve-report --glb`),
rendered with Workbench inside Blender:

    build/venvs/bpy-4.5.15/bin/python scripts/solve_contact_sheet.py SOLVED.glb piano|violin OUT_PREFIX [FRAMES]

(the bpy module from PyPI that scripts/dev installs: Debian's Blender 3.4
cannot import a glTF with Debian's numpy)

writes OUT_PREFIX-<view>.png for each of the instrument's views (piano: side,
back; violin: front, chin, side, above), each a 4 × 2 sheet of FRAMES (8) frames spread
evenly across the clip, the frame number in each tile's name order
(left to right, top to bottom). Tiles are joined by ffmpeg.
"""
import os
import subprocess
import sys
import tempfile

import bpy
from mathutils import Vector

# (camera location, aim point), Blender axes: the performer faces -Y, +X is their left.
VIEWS = {
    "piano": {"side": ((-1.5, -0.30, 1.05), (0.0, -0.30, 0.75)),
              "back": ((0.35, 1.40, 1.75), (0.0, -0.35, 0.70))},
    "violin": {"front": ((0.0, -2.6, 1.25), (0.0, -0.1, 1.15)),
               "chin": ((0.45, -0.75, 1.70), (0.05, -0.12, 1.52)),
               "side": ((-1.6, -0.35, 1.45), (0.05, -0.25, 1.40)),
               "above": ((0.05, -0.35, 3.0), (0.05, -0.30, 1.45))},
}
TILE_W, TILE_H = 360, 270


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
    glb, instrument, prefix = argv[0], argv[1], argv[2]
    count = int(argv[3]) if len(argv) > 3 else 8
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=os.path.abspath(glb))
    scene = bpy.context.scene
    actions = list(bpy.data.actions)
    start, end = (int(min(a.frame_range[0] for a in actions)), int(max(a.frame_range[1] for a in actions))) if actions else (1, 1)
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.display.shading.color_type = "MATERIAL"
    scene.display.shading.light = "STUDIO"
    scene.render.resolution_x, scene.render.resolution_y = TILE_W, TILE_H
    world = bpy.data.worlds.new("sheet")
    world.color = (0.62, 0.64, 0.68)
    scene.world = world
    camera = bpy.data.objects.new("sheet camera", bpy.data.cameras.new("sheet camera"))
    camera.data.lens = 40
    scene.collection.objects.link(camera)
    scene.camera = camera
    frames = [round(start + (end - start) * (i + 0.5) / count) for i in range(count)]
    for view, (location, aim) in VIEWS[instrument].items():
        camera.location = Vector(location)
        camera.rotation_euler = (Vector(aim) - Vector(location)).to_track_quat("-Z", "Y").to_euler()
        with tempfile.TemporaryDirectory() as work:
            for i, f in enumerate(frames):
                scene.frame_set(f)
                scene.render.filepath = os.path.join(work, f"tile_{i:02d}.png")
                bpy.ops.render.render(write_still=True)
            out = f"{prefix}-{view}.png"
            subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-i", os.path.join(work, "tile_%02d.png"),
                            "-vf", f"tile=4x{(count + 3) // 4}:padding=4:color=white", "-frames:v", "1", out], check=True)
            print(f"solve_contact_sheet: {out} (frames {frames})", flush=True)


main()
