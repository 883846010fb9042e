"""The violin's bow planned from the sound (motion/bowing.h): a bake of a
violin recording with the shipped model draws each note's bow (the default),
where the model's own right hand barely moves it; `bow="keypoints"` /
`--bow keypoints` keep the model's; the CLI and `_a2b.bake_poses` agree; a
wrong value is refused in one sentence."""
import numpy as np
import pytest

from a2b_paths import ROOT

RIG = str(ROOT / "rigs/violinist.json")
MODEL = str(ROOT / "models/violin.safetensors")


@pytest.fixture(scope="module")
def violin_take(tmp_path_factory, cli):
    out = tmp_path_factory.mktemp("bowing") / "take"
    r = cli("synth", "--instrument", "violin", "--score", ROOT / "examples/violin_phrase.mid", "--out", out, "--quiet")
    assert r.returncode == 0, r.stderr
    return out


def bow_travel(a2b_module, audio, **kw):
    """The bow's frog path length (m) over the clip at 24 fps, and the poses."""
    times = list(np.arange(0, a2b_module.audio_info(str(audio))["seconds"] - 0.05, 1 / 24))
    p = a2b_module.bake_poses(RIG, times, audio=str(audio), model=MODEL, **kw)
    bow = p["props"].index("bow")
    frog = np.asarray(p["prop_locations"])[:, bow]
    return float(np.linalg.norm(np.diff(frog, axis=0), axis=1).sum()), p


def test_the_planned_bow_bows(a2b_module, violin_take):
    audio = violin_take / "audio.wav"
    planned, p = bow_travel(a2b_module, audio)
    model, _ = bow_travel(a2b_module, audio, bow="keypoints")
    same, _ = bow_travel(a2b_module, audio, bow="sound")
    seconds = a2b_module.audio_info(str(audio))["seconds"]
    print(f"frog travel over {seconds:.1f} s: planned from the sound {planned:.2f} m, the model's hand {model:.2f} m")
    assert same == planned  # the default is the sound
    assert planned > 2 * model
    assert planned / seconds > 0.15  # m/s: the bow is drawn, not held
    assert np.isfinite(np.asarray(p["rotations"])).all()


def test_cli_bake_takes_the_choice(cli, violin_take, tmp_path):
    audio = violin_take / "audio.wav"
    clips = {}
    for bow in ("", "sound", "keypoints"):
        out = tmp_path / f"{bow or 'default'}.glb"
        r = cli("bake", audio, "--instrument", "violin", "-o", out, *(["--bow", bow] if bow else []))
        assert r.returncode == 0, r.stderr
        clips[bow] = out.read_bytes()
    assert clips[""] == clips["sound"]
    assert clips["sound"] != clips["keypoints"]


def test_a_wrong_bow_is_refused(cli, a2b_module, violin_take, tmp_path):
    audio = violin_take / "audio.wav"
    r = cli("bake", audio, "--instrument", "violin", "-o", tmp_path / "x.glb", "--bow", "model")
    assert r.returncode != 0
    assert "--bow: 'model' is not one of sound, keypoints" in r.stderr
    assert not (tmp_path / "x.glb").exists()
    with pytest.raises(a2b_module.InvalidInput, match="bow must be 'sound' or 'keypoints'"):
        a2b_module.bake_poses(RIG, [0.0], audio=str(audio), model=MODEL, bow="tip")


def test_solve_report_refuses_audio_for_the_piano(cli, tmp_path):
    # --audio plans a violin's bow; for a piano it used to be ignored without a word.
    piece = ROOT / "examples/piano_phrase.mid"
    take = tmp_path / "take"
    assert cli("synth", "--instrument", "piano", "--score", piece, "--out", take, "--quiet").returncode == 0
    keypoints = tmp_path / "k.npy"
    r = cli("predict", take / "audio.wav", "--model", ROOT / "models/piano.safetensors", "-o", keypoints)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "r.json"
    r = cli("solve-report", "--score", piece, "--instrument", "piano", "--keypoints", keypoints,
            "--audio", take / "audio.wav", "-o", out)
    assert r.returncode != 0
    assert "--audio plans a violin's bow" in r.stderr and r.stderr.count("\n") == 1, r.stderr
    assert not out.exists()
    r = cli("solve-report", "--score", piece, "--instrument", "piano", "--keypoints", keypoints, "-o", out)
    assert r.returncode == 0, r.stderr
