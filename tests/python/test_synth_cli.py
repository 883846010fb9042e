"""a2b synth and a2b dataset from the shell: a user's MIDI file, a generated
piece, and bad input (truncated MIDI, no notes on the channel, a soundfont
that does not load, malformed OpenPose) that must end in one clear sentence."""
import json
import pathlib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
RIGHT_WRIST, LEFT_WRIST = 4, 7  # OpenPose BODY_25


def wrist_x(take, point):
    """The x of a body point in every frame of a take."""
    xs = []
    for frame in sorted((take / "pose").glob("*_keypoints.json")):
        people = json.loads(frame.read_text())["people"]
        xs.append(people[0]["pose_keypoints_2d"][point * 3])
    return np.array(xs)


def test_synth_plays_a_users_midi_file_and_dataset_reads_it(cli, tmp_path):
    take = tmp_path / "take"
    r = cli("synth", "--instrument", "piano", "--score", ROOT / "examples" / "piano_phrase.mid", "--out", take)
    assert r.returncode == 0, r.stderr
    side = json.loads((take / "take.json").read_text())
    assert side["image_width"] == 1920 and side["image_height"] == 1080 and side["fps"] == 24
    assert side["instrument"] == "piano" and (take / side["audio"]).exists()
    frames = sorted((take / "pose").glob("*_keypoints.json"))
    assert len(frames) == side["frames"] > 24 * 10
    person = json.loads(frames[0].read_text())["people"][0]
    assert len(person["pose_keypoints_2d"]) == 75 and len(person["hand_left_keypoints_2d"]) == 63
    ds = tmp_path / "ds"
    r = cli("dataset", take, "-o", ds)
    assert r.returncode == 0, r.stderr
    index = json.loads((ds / "index.json").read_text())
    k = np.load(ds / index["sequences"][0]["keypoints"])
    f = np.load(ds / index["sequences"][0]["features"])
    assert k.shape[1:] == (50, 2) and f.shape == (k.shape[0], 28)
    assert json.loads((ds / "ingest_report.json").read_text())["frames"] == side["frames"]


def test_bad_midi_and_soundfont_give_one_clear_sentence(cli, tmp_path):
    midi = (ROOT / "examples" / "piano_phrase.mid").read_bytes()
    cut = tmp_path / "cut.mid"
    cut.write_bytes(midi[: len(midi) // 2])
    r = cli("synth", "--instrument", "piano", "--score", cut, "--out", tmp_path / "a")
    assert r.returncode == 1 and "cut.mid" in r.stderr and "truncated" in r.stderr, r.stderr
    r = cli("synth", "--instrument", "violin", "--score", ROOT / "examples" / "piano_phrase.mid", "--channel", "5",
            "--out", tmp_path / "b")
    assert r.returncode == 1 and "no notes on any track, channel 5" in r.stderr, r.stderr
    bad_sf = tmp_path / "bad.sf2"
    bad_sf.write_bytes(b"RIFF\x00\x00\x00\x00sfbk garbage")
    r = cli("synth", "--instrument", "piano", "--generate", "3", "--soundfont", bad_sf, "--out", tmp_path / "c")
    assert r.returncode == 1 and "bad.sf2" in r.stderr and "cannot load" in r.stderr, r.stderr
    assert not (tmp_path / "c" / "take.json").exists()
    assert "Traceback" not in r.stderr and "terminate" not in r.stderr


def test_dataset_counts_malformed_frames_and_refuses_when_nothing_is_left(cli, tmp_path):
    take = tmp_path / "take"
    assert cli("synth", "--instrument", "violin", "--generate", "6", "--seed", "2", "--out", take).returncode == 0
    frames = sorted((take / "pose").glob("*_keypoints.json"))
    frames[3].write_text("{not json")
    frames[4].write_text('{"people": [{"pose_keypoints_2d": [1, 2]}]}')
    r = cli("dataset", take, "-o", tmp_path / "ds")
    assert r.returncode == 0, r.stderr
    report = json.loads((tmp_path / "ds" / "ingest_report.json").read_text())
    assert report["dropped"]["malformed"] == 2
    for f in frames:
        f.write_text('{"version": 1.3, "people": []}')
    r = cli("dataset", take, "--reference", take, "-o", tmp_path / "ds2")
    assert r.returncode == 1 and "no frame with every body point" in r.stderr, r.stderr


def test_transpose_moves_the_performer_up_the_keyboard_and_refuses_what_it_cannot(cli, tmp_path):
    """--transpose 12 plays the piece an octave higher: the right wrist further
    toward the treble in every frame of the image (the camera faces the
    pianist, so the treble is at smaller x); fractions, a generated piece and
    a step beyond two octaves are refused, and no take is left behind."""
    mid = ROOT / "examples" / "piano_phrase.mid"
    for name, extra in (("at", []), ("up", ["--transpose", "12"])):
        r = cli("synth", "--instrument", "piano", "--score", mid, "--seed", "3", "--out", tmp_path / name, *extra)
        assert r.returncode == 0, r.stderr
    side = json.loads((tmp_path / "up" / "take.json").read_text())
    assert side["source"].endswith(", transposed +12")
    at, up = wrist_x(tmp_path / "at", RIGHT_WRIST), wrist_x(tmp_path / "up", RIGHT_WRIST)
    assert len(at) == len(up) and np.median(at - up) > 50, np.median(at - up)

    for extra, said in ((["--transpose", "2.5"], "option --transpose: 2.5 is not a whole number of semitones"),
                        (["--transpose", "30"], "option --transpose: 30 is outside [-24, 24]")):
        r = cli("synth", "--instrument", "piano", "--score", mid, "--out", tmp_path / "bad", *extra)
        assert r.returncode == 1 and said in r.stderr, r.stderr
    r = cli("synth", "--instrument", "piano", "--generate", "2", "--transpose", "3", "--out", tmp_path / "bad")
    assert r.returncode == 1 and "--transpose" in r.stderr, r.stderr
    assert not (tmp_path / "bad").exists()


def test_arrange_plays_the_left_hand_as_a_stride_bass_and_refuses_what_it_cannot(cli, tmp_path):
    """--arrange stride plays the left hand as a stride bass over the piece's
    harmony: the left wrist leaps between the bass and the chord, so it
    travels further along the keyboard than in the piece as written; the
    right hand plays as written. An unknown figure, a violin and a generated
    piece are refused, and no take is left behind."""
    mid = ROOT / "examples" / "piano_phrase.mid"
    for name, extra in (("written", []), ("stride", ["--arrange", "stride"])):
        r = cli("synth", "--instrument", "piano", "--score", mid, "--seed", "3", "--out", tmp_path / name, *extra)
        assert r.returncode == 0, r.stderr
    side = json.loads((tmp_path / "stride" / "take.json").read_text())
    assert side["source"].endswith(", left hand arranged: stride"), side["source"]
    written, stride = wrist_x(tmp_path / "written", LEFT_WRIST), wrist_x(tmp_path / "stride", LEFT_WRIST)
    travel = lambda x: np.abs(np.diff(x)).sum()
    assert travel(stride) > 1.5 * travel(written), (travel(stride), travel(written))
    assert np.array_equal(wrist_x(tmp_path / "written", RIGHT_WRIST), wrist_x(tmp_path / "stride", RIGHT_WRIST))

    for args, said in ((["--instrument", "piano", "--score", mid, "--arrange", "boogie"],
                        "option --arrange: 'boogie' is not one of alberti, broken, stride, waltz, block"),
                       (["--instrument", "violin", "--score", ROOT / "examples" / "violin_phrase.mid", "--arrange", "waltz"],
                        "option --arrange plays a piano's left hand"),
                       (["--instrument", "piano", "--generate", "2", "--arrange", "waltz"],
                        "option --arrange plays a --score's left hand")):
        r = cli("synth", *args, "--out", tmp_path / "bad")
        assert r.returncode == 1 and said in r.stderr, r.stderr
    assert not (tmp_path / "bad").exists()
