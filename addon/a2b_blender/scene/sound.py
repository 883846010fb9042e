"""Sound strips across Blender versions (5.0 renamed `sequences` to `strips`)."""
import os
import tempfile

import bpy


def strips(scene):
    editor = scene.sequence_editor
    if editor is None:
        return None
    return editor.strips if hasattr(editor, "strips") else editor.sequences


def active_sound_strip(scene):
    """The Sequencer's active strip when it is a sound strip, else None."""
    editor = scene.sequence_editor
    if editor is None:
        return None
    strip = editor.active_strip
    return strip if strip is not None and strip.type == "SOUND" else None


def sound_strips(scene):
    """The Sequencer's sound strips, in the order they start (then by channel)."""
    return sorted((s for s in strips(scene) or () if s.type == "SOUND"),
                  key=lambda s: (s.frame_final_start, s.channel))


def find_sound_strip(scene, filepath, frame):
    """A sound strip that already plays `filepath` from scene `frame` (an
    earlier bake's), or None: a re-bake reuses it rather than play the
    recording twice."""
    collection = strips(scene)
    wanted = os.path.normpath(os.path.abspath(filepath))
    for strip in collection or ():
        sound = getattr(strip, "sound", None)
        if sound is None or sound.packed_file is not None or strip.frame_start != frame:
            continue
        if os.path.normpath(bpy.path.abspath(sound.filepath, library=sound.library)) == wanted:
            return strip
    return None


def add_sound_strip(scene, name, filepath, frame, length=1):
    """A sound strip of `filepath` starting at scene `frame`, in the first
    channel free over frames [frame, frame + length) (bake after bake, the
    strips of earlier bakes share channels wherever they do not overlap).
    a2b checks the audio itself beforehand: Blender accepts any file here."""
    scene.sequence_editor_create()
    collection = strips(scene)
    end = frame + max(int(length), 1)
    busy = {s.channel for s in collection if s.frame_final_start < end and frame < s.frame_final_end}
    channel = next((c for c in range(1, 129) if c not in busy), None)
    if channel is None:
        raise ValueError(f"the Sequencer has no channel free over frames {frame}-{end - 1} for the sound strip "
                         "of this bake: remove some strips there")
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
