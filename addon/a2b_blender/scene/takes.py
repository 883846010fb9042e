"""Takes: each bake of an armature is a take, named after its recording.
A new take's sound is the one heard: the sound strips of the armature's
earlier takes that play during it are muted (option: kept playing). With
Take Strips, each take also goes into an NLA track of its own on the
armature, and the earlier takes' tracks that play during it are muted, so
that the new take alone plays while the earlier ones stay one click away
(unmute in the NLA editor). Takes at other frames (a batch over the
Sequencer's strips, one after another) are left alone."""
TAKE_OF = "a2b_take_of"  # custom property: the armature a sound strip or an Action is a take of


def tag(item, armature):
    item[TAKE_OF] = armature.name


def is_take_of(item, armature):
    return item.get(TAKE_OF) == armature.name


def _is_take_track(track, armature):
    """NLA tracks hold no custom properties: a take's track is one whose strips play takes' Actions."""
    return any(strip.action is not None and is_take_of(strip.action, armature) for strip in track.strips)


def _overlaps(start, end, frames):
    return start < frames[1] and frames[0] < end


def mute_earlier_sounds(strips, armature, keep, frames):
    """Mutes the sound strips of `armature`'s earlier takes that play during
    `frames` ([first, end)), except `keep`; returns the strips it muted (to
    unmute if the bake fails)."""
    muted = []
    for strip in strips or ():
        if strip != keep and is_take_of(strip, armature) and not strip.mute and \
                _overlaps(strip.frame_final_start, strip.frame_final_end, frames):
            strip.mute = True
            muted.append(strip)
    return muted


def push_take(armature, action, start, frames):
    """An NLA track named after the take, with the action as a strip from
    frame `start`; the earlier takes' tracks that play during `frames` are
    muted. Returns (the new track, the tracks it muted)."""
    data = armature.animation_data
    muted = []
    for track in data.nla_tracks:
        if _is_take_track(track, armature) and not track.mute and \
                any(_overlaps(s.frame_start, s.frame_end, frames) for s in track.strips):
            track.mute = True
            muted.append(track)
    track = data.nla_tracks.new()
    track.name = action.name
    tag(action, armature)
    strip = track.strips.new(action.name, int(start), action)
    strip.name = action.name
    slot = getattr(data, "action_slot", None)
    if slot is not None and hasattr(strip, "action_slot"):
        strip.action_slot = slot
    return track, muted
