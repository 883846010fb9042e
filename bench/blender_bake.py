"""Baking a 10-minute piece onto the a2b violinist inside Blender — inference,
IK and key writing, through the add-on's own operator — beside the time the
same keys take through keyframe_insert, in one run.

    blender -b --factory-startup --python-exit-code 1 -P bench/blender_bake.py -- [--minutes 10] [--model M]
    build/venvs/bpy-5.0.1/bin/python bench/blender_bake.py -- [--minutes 10]
    ... bench/blender_bake.py -- --target mixamo   # a Mixamo-like character through the bone map (the retarget)

Target: the bake ≤ 5 s on this machine, with and without key reduction.
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.environ.get("A2B_BUILD", os.path.join(ROOT, "build"))


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser()
    parser.add_argument("--minutes", type=float, default=10)
    parser.add_argument("--model", default=os.path.join(ROOT, "models", "violin.safetensors"))
    parser.add_argument("--insert-seconds", type=float, default=60,
                        help="how much of the clip to key through keyframe_insert (it is ~200x slower); "
                             "its rate is extrapolated to the whole clip")
    parser.add_argument("--target", choices=["a2b", "mixamo"], default="a2b",
                        help="bake onto the a2b violinist, or onto tests/blender/mixamo_like.py's character through "
                             "the Mixamo bone map (no keyframe_insert comparison then)")
    args = parser.parse_args(argv)

    import bpy
    import numpy as np

    bpy.ops.wm.read_factory_settings(use_empty=True)
    sys.path.insert(0, os.path.join(BUILD, "addon"))
    import a2b_blender
    from a2b_blender.anim.keys import action_fcurves

    a2b_blender.register()
    folder = tempfile.mkdtemp(prefix="a2b_bench_")
    audio = os.path.join(folder, "ten minutes.flac")
    example = os.path.join(ROOT, "examples", "piano_phrase.flac")
    repeats = int(args.minutes * 60 / 10.5) + 1
    subprocess.run(["sox", example, audio, "repeat", str(repeats - 1), "trim", "0", str(args.minutes * 60)], check=True)

    scene = bpy.context.scene
    settings = scene.a2b
    settings.instrument = "violin"
    settings.model_path = args.model
    settings.audio_path = audio
    bpy.ops.a2b.add_performer()
    arm = settings.target
    if args.target == "mixamo":
        sys.path.insert(0, os.path.join(ROOT, "tests", "blender"))
        import mixamo_like

        arm = settings.target = mixamo_like.build(bpy.context, "dancer", location=(2.0, 0.0, 0.0))
        settings.bone_map = "mixamo"

    start = time.perf_counter()
    bpy.ops.a2b.bake_performance()
    bake_seconds = time.perf_counter() - start
    curves = action_fcurves(arm.animation_data.action)
    keys = sum(len(fc.keyframe_points) for fc in curves)
    frames = scene.frame_end - scene.frame_start + 1
    if args.target == "mixamo":
        print(f"\nbake of {args.minutes:g} min at 24 fps onto a Mixamo-like character (retargeted) in Blender "
              f"{bpy.app.version_string}: {frames} frames, {len(curves)} F-curves, {keys} keys in "
              f"{bake_seconds:.2f} s\n\ntarget: bake <= 5 s ({'met' if bake_seconds <= 5 else 'NOT met'})")
        return

    # The same keys through keyframe_insert, into a fresh action.
    values = {}
    for fc in curves:
        co = np.empty(2 * len(fc.keyframe_points), np.float32)
        fc.keyframe_points.foreach_get("co", co)
        values.setdefault(fc.data_path, [None] * 4)[fc.array_index] = co[1::2]
    arm.animation_data.action = None
    bones = [(path.split('"')[1], np.stack(v, 1)) for path, v in values.items()]
    insert_frames = min(frames, int(args.insert_seconds * 24))
    start = time.perf_counter()
    for f in range(insert_frames):
        frame = scene.frame_start + f
        for name, q in bones:
            pose = arm.pose.bones[name]
            pose.rotation_quaternion = q[f]
            pose.keyframe_insert("rotation_quaternion", frame=frame)
    insert_rate = insert_frames * len(curves) / (time.perf_counter() - start)
    insert_seconds = keys / insert_rate

    # The same bake with key reduction (the core's, 0.5°, Bezier keys with free handles).
    settings.reduce_keys = True
    settings.reduce_tolerance = 0.5
    start = time.perf_counter()
    bpy.ops.a2b.bake_performance()
    reduced_seconds = time.perf_counter() - start
    reduced = sum(len(fc.keyframe_points) for fc in action_fcurves(arm.animation_data.action))

    print(f"\nbake of {args.minutes:g} min at 24 fps onto the violinist in Blender {bpy.app.version_string}: "
          f"{frames} frames, {len(curves)} F-curves, {keys} keys\n")
    print(f"{'':42s} {'seconds':>8s} {'keys/s':>12s}")
    print(f"{'a2b.bake_performance (inference+IK+keys)':42s} {bake_seconds:8.2f} {keys / bake_seconds:12.0f}")
    label = f"the same keys via keyframe_insert{'' if insert_frames == frames else ' (*)'}"
    print(f"{label:42s} {insert_seconds:8.2f} {insert_rate:12.0f}")
    print(f"{'the bake with key reduction (0.5°, Bezier)':42s} {reduced_seconds:8.2f} {'':>12s}  "
          f"{reduced} keys: {settings.last_bake.split('(')[-1].rstrip(')')}")
    if insert_frames < frames:
        print(f"(*) {insert_frames} of {frames} frames keyed, the rate extrapolated to the whole clip")
    print(f"\ntarget: bake <= 5 s ({'met' if bake_seconds <= 5 else 'NOT met'}), with key reduction "
          f"({'met' if reduced_seconds <= 5 else 'NOT met'})")


if __name__ == "__main__":
    main()
    sys.stdout.flush()
    os._exit(0)  # the bpy 4.5 module can deadlock in its exit handlers after using sound
