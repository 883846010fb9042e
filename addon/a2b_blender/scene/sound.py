"""Sound strips across Blender versions (5.0 renamed `sequences` to `strips`)."""
import os
import tempfile

import bpy


def strips(scene):
    editor = scene.sequence_editor
    if editor is None:
        return None
    return editor.strips if hasattr(editor, "strips") else editor.sequences


def add_sound_strip(scene, name, filepath, frame):
    """A sound strip of `filepath` starting at scene `frame`, in the first
    channel free over its length. a2b checks the audio itself beforehand:
    Blender accepts any file here."""
    scene.sequence_editor_create()
    collection = strips(scene)
    used = {s.channel for s in collection}
    channel = next(c for c in range(1, 129) if c not in used)
    return collection.new_sound(name, filepath, channel, frame)


def strip_source(scene, strip):
    """(audio path, seconds of the recording at the strip's frame_start, the
    clip's name, whether the path is a temporary file to remove after the
    bake): the strip's sound plays sample 0 at strip.frame_start, so scene
    frame f is at (f − frame_start) / fps + sound_offset seconds. A path
    relative to the .blend ('//take.flac') is made absolute against the .blend
    (or the library it comes from), never the working folder; a packed sound
    is written to a temporary file, since the core reads files."""
    sound = strip.sound
    if sound is None:
        raise ValueError(f"sound strip '{strip.name}' has no sound")
    name = os.path.splitext(os.path.basename(sound.filepath))[0] or strip.name
    offset = getattr(strip, "sound_offset", 0.0)
    packed = sound.packed_file
    if packed is None:
        return os.path.normpath(bpy.path.abspath(sound.filepath, library=sound.library)), offset, name, False
    suffix = os.path.splitext(sound.filepath)[1] or ".wav"
    handle, path = tempfile.mkstemp(prefix=f"a2b_packed_{name}_", suffix=suffix)
    with os.fdopen(handle, "wb") as out:
        out.write(bytes(packed.data))
    return path, offset, name, True
