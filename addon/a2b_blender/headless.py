"""The whole job without the UI, for render farms and CI:

    blender -b --factory-startup --python-exit-code 1 -P build/addon/a2b_blender/headless.py -- \\
        --audio take.flac --instrument violin --out scene.blend [--fbx F.fbx] [--glb G.glb] [--render frame.png]

`--audio` may also be a folder: every recording in it (by name) is baked onto
the one performer, one take (Action) each, all from the start frame (with
--take-strips each in an NLA track; the last take is the one heard).

or, with the bpy module from PyPI:  python headless.py -- --audio … (same options).
Adds the performer, bakes the recording onto it, saves the .blend (written to
a temporary name and renamed), exports and renders on request. A failure
prints one line `a2b: error: …` and exits 1.
"""
import argparse
import math
import os
import sys


def parse(argv):
    argv = argv[argv.index("--") + 1:] if "--" in argv else []
    parser = argparse.ArgumentParser(prog="headless.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("--audio", required=True, help="the recording, or a folder of recordings (one take each)")
    parser.add_argument("--take-strips", action="store_true", help="put each take in an NLA track of its own")
    parser.add_argument("--instrument", choices=["piano", "violin"], required=True)
    parser.add_argument("--out", required=True, help="the .blend to write")
    parser.add_argument("--model", default="", help="model file (default: the add-on's models/<instrument>.safetensors)")
    parser.add_argument("--fps", type=float, default=24.0, help="scene frame rate (23.976, 29.97 … exactly)")
    parser.add_argument("--start", type=int, default=1, help="scene frame of the recording's first sample")
    parser.add_argument("--smoothing", type=float, default=6.0, help="low-pass cut-off in Hz (0: none)")
    parser.add_argument("--fbx", help="also export FBX here (Unity preset)")
    parser.add_argument("--fbx-preset", choices=["unity", "unreal"], default="unity")
    parser.add_argument("--glb", help="also export glTF binary here")
    parser.add_argument("--render", help="render the middle frame to this PNG (Workbench)")
    return parser.parse_args(argv)


def fail(message):
    print(f"a2b: error: {message}", file=sys.stderr, flush=True)
    if "bpy" in sys.modules and running_as_bpy_module():
        # The bpy 4.5 module can hang in its exit handlers (even before any sound was played): leave without them.
        sys.stdout.flush()
        os._exit(1)
    sys.exit(1)


def set_fps(scene, fps, a2b):
    """--fps as `a2b bake --fps` reads it: the core's exact rational num/den,
    an NTSC rate (den 1001) as N / 1.001, any other as num / den in lowest terms."""
    try:
        num, den = a2b.frame_rate(fps)
    except a2b.InvalidInput as error:
        fail(str(error))
    if den == 1001:
        scene.render.fps, scene.render.fps_base = num // 1000, 1.001
    else:
        common = math.gcd(num, den)
        scene.render.fps, scene.render.fps_base = num // common, den / common


# Camera (location, aim) relative to the performer, per instrument: the
# pianist seen from the right side and above, so the upright piano does not
# hide the hands; the violinist from the front, a little to the violin's side,
# from the hips up.
CAMERA_VIEWS = {
    "piano": ((-3.6, -1.3, 2.9), (0.0, -0.25, 0.8)),
    "violin": ((0.8, -3.0, 1.5), (0.05, -0.3, 1.2)),
}


def add_camera(scene, armature, instrument):
    import bpy
    from mathutils import Vector

    camera = bpy.data.objects.new("a2b camera", bpy.data.cameras.new("a2b camera"))
    scene.collection.objects.link(camera)
    offset, aim = CAMERA_VIEWS[instrument]
    base = armature.matrix_world.translation
    camera.location = base + Vector(offset)
    camera.rotation_euler = (base + Vector(aim) - camera.location).to_track_quat("-Z", "Y").to_euler()
    scene.camera = camera
    light = bpy.data.objects.new("a2b light", bpy.data.lights.new("a2b light", "SUN"))
    scene.collection.objects.link(light)
    light.rotation_euler = (0.8, 0.2, 0.4)
    world = bpy.data.worlds.new("a2b world")  # Workbench renders the world colour as the background
    world.color = (0.62, 0.64, 0.68)
    scene.world = world


def save_blend(bpy, path):
    """Saves a copy of the session to `path` through a temporary name beside
    it, renamed when complete: a failure or a kill never leaves a partial
    .blend under the final name. The temporary of a killed run is removed
    first (Blender would otherwise keep it as a .blend1 backup)."""
    temp = os.path.join(os.path.dirname(path), "." + os.path.basename(path) + ".a2b-tmp.blend")
    leftovers = (temp, temp + "1", temp + "@")  # Blender writes name@, then renames it; name1 is its backup
    for leftover in leftovers:
        if os.path.exists(leftover):
            os.remove(leftover)
    try:
        bpy.ops.wm.save_as_mainfile(filepath=temp, copy=True)
        os.replace(temp, path)
    except (RuntimeError, OSError) as error:
        fail(f"--out {path}: could not save the .blend ({error})")
    finally:
        for leftover in leftovers:
            if os.path.exists(leftover):
                os.remove(leftover)


def load_addon():
    """Registers the add-on this script belongs to and returns its module. An
    installed copy (in one of Blender's add-on folders) is enabled as Blender
    enables add-ons, through addon_utils: imported plainly, it lacks the
    '__addon_enabled__' mark and Blender warns of a "possible name collision"
    each time it scans its add-ons. The staged build folder, which is no
    add-on folder, is imported from beside this file."""
    import importlib

    import addon_utils

    folder, name = os.path.split(os.path.dirname(os.path.abspath(__file__)))
    if any(os.path.isdir(p) and os.path.samefile(p, folder) for p in addon_utils.paths()):
        module = addon_utils.enable(name, default_set=False)
        if module is None:
            fail(f"the add-on '{name}' in {folder} could not be enabled (Blender says why above)")
        return module
    sys.path.insert(0, folder)
    module = importlib.import_module(name)
    module.register()
    return module


AUDIO_EXTENSIONS = (".wav", ".flac", ".ogg", ".mp3", ".aif", ".aiff")


def recordings_of(args):
    """The recordings to bake: --audio itself, or the audio files of the folder it names, by name."""
    if not os.path.isdir(args.audio):
        return [os.path.abspath(args.audio)]
    found = sorted(os.path.join(args.audio, n) for n in os.listdir(args.audio)
                   if n.lower().endswith(AUDIO_EXTENSIONS) and not n.startswith("."))
    if not found:
        fail(f"--audio {args.audio}: the folder holds no recordings ({', '.join(AUDIO_EXTENSIONS)})")
    if len(found) > 1 and (args.fbx or args.glb):
        fail(f"--audio {args.audio}: {len(found)} recordings make {len(found)} takes; --fbx and --glb export one "
             "clip: export each take from the .blend (a2b.export_clip)")
    return [os.path.abspath(f) for f in found]


def main():
    args = parse(sys.argv)
    import bpy

    if "bpy" in sys.modules and not bpy.app.background:
        fail("headless.py runs in the background: blender -b … or python with the bpy module")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    native = load_addon().core.native
    if native.problem():
        fail(native.problem())
    scene = bpy.context.scene
    set_fps(scene, args.fps, native.load())
    settings = scene.a2b
    settings.instrument = args.instrument
    settings.take_strips = args.take_strips
    recordings = recordings_of(args)
    settings.start_frame = args.start
    settings.smoothing_hz = args.smoothing
    if args.model:
        settings.model_path = os.path.abspath(args.model)
    out_folder = os.path.dirname(os.path.abspath(args.out))
    if not os.path.isdir(out_folder):
        fail(f"--out {args.out}: folder '{out_folder}' does not exist")

    def run(operator, what):
        try:
            result = operator()
        except RuntimeError as error:  # the operator's error report
            fail(str(error).replace("Error: ", "", 1).strip())
        if "FINISHED" not in result:
            fail(f"{what} was cancelled")

    run(bpy.ops.a2b.add_performer, "adding the performer")
    for number, recording in enumerate(recordings, 1):
        settings.audio_path = recording
        run(bpy.ops.a2b.bake_performance, f"the bake of {os.path.basename(recording)}")
        print(f"a2b: take {number} of {len(recordings)}: {settings.last_bake}", flush=True)
    armature = settings.target

    save_blend(bpy, os.path.abspath(args.out))
    print(f"a2b: saved {args.out}", flush=True)

    for path, fmt in ((args.fbx, "FBX_UNITY" if args.fbx_preset == "unity" else "FBX_UNREAL"), (args.glb, "GLB")):
        if path:
            settings.export_format = fmt
            settings.export_path = os.path.abspath(path)
            run(bpy.ops.a2b.export_clip, f"the {fmt} export")
            print(f"a2b: exported {path}", flush=True)

    if args.render:
        add_camera(scene, armature, args.instrument)
        scene.render.engine = "BLENDER_WORKBENCH"
        scene.render.resolution_x, scene.render.resolution_y = 960, 540
        scene.frame_set((scene.frame_start + scene.frame_end) // 2)
        scene.render.filepath = os.path.abspath(args.render)
        bpy.ops.render.render(write_still=True)
        print(f"a2b: rendered {args.render}", flush=True)


def running_as_bpy_module():
    import bpy

    return not bpy.app.binary_path or not os.path.basename(bpy.app.binary_path).startswith("blender")


if __name__ == "__main__":
    main()
    if running_as_bpy_module():
        # The bpy 4.5 module can deadlock in its exit handlers once the sound
        # system has been used: everything is written, so leave without them.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(0)
