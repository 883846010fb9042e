"""A seeded fuzzer of a2b's command lines (issue 17): every command with random
combinations of valid and invalid options, values and files. Each run must end
with exit 0 or 1 — never 3 (internal error), a signal or a hang — and on exit
1 with one `a2b: error:` sentence and nothing left in its output folder; no
run may change a byte of an input.

Short and deterministic in the test suite (test_hardening2.py::
test_argument_fuzzer: seed 17, at most 40 command lines, 50 s); a longer run:

    /usr/bin/python3 tests/python/cli_fuzz.py --seed 1 --runs 100000 --seconds 600

(prints each failing command line; exit status 1 if any failed).
"""
import argparse
import hashlib
import os
import pathlib
import random
import shutil
import subprocess
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from a2b_paths import ADDON_STAGE, CLI, ROOT  # noqa: E402

NUMBERS = ["0", "1", "2", "-1", "0.5", "24", "29.97", "120", "1e9", "1e-30", "nan", "inf", "-inf", "1e309", "",
           "abc", "0x10", "3.5.1", "٣"]


def make_inputs(folder, a2b_module):
    """The files every command line draws from; made once, never changed."""
    from model_tools import metadata, random_tensors, write_random_model, write_safetensors

    folder.mkdir(parents=True, exist_ok=True)
    f = {}

    def run(*args):
        r = subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True)
        assert r.returncode == 0, (args, r.stderr)

    f["audio"] = folder / "a.flac"
    shutil.copy(ROOT / "examples" / "piano_phrase.flac", f["audio"])
    f["midi"] = folder / "s.mid"
    shutil.copy(ROOT / "examples" / "piano_phrase.mid", f["midi"])
    f["rig"] = folder / "pianist.json"
    shutil.copy(ROOT / "rigs" / "pianist.json", f["rig"])
    f["model"] = write_random_model(folder / "piano.safetensors", a2b_module, seed=3, hidden=8, k=4)
    f["violin_model"] = folder / "violin.safetensors"
    write_safetensors(f["violin_model"], random_tensors(3, 8, 4), metadata(a2b_module, instrument="violin"))
    f["keypoints"] = folder / "k.npy"
    run("predict", f["audio"], "--model", f["model"], "-o", f["keypoints"])
    f["take"] = folder / "take"
    run("synth", "--generate", 2, "--seed", 2, "--out", f["take"], "--quiet")
    f["take2"] = folder / "take2"
    run("synth", "--generate", 2, "--seed", 3, "--out", f["take2"], "--quiet", "--split", "test")
    f["dataset"] = folder / "ds"
    run("dataset", f["take"], f["take2"], "-o", f["dataset"], "--quiet", "--min-segment", 0.5)
    f["garbage"] = folder / "garbage.wav"
    f["garbage"].write_bytes(bytes(random.Random(1).getrandbits(8) for _ in range(3000)))
    f["empty"] = folder / "empty.wav"
    f["empty"].write_bytes(b"")
    f["text"] = folder / "notes.json"
    f["text"].write_text('{"not": "what a2b expects"}')
    f["folder"] = folder / "a folder"
    f["folder"].mkdir(exist_ok=True)
    f["missing"] = folder / "missing.wav"
    return f


def digest(path):
    """The bytes of a file, or the names and bytes of everything below a folder."""
    h = hashlib.sha256()
    for p in [path] if not path.is_dir() else sorted(path.rglob("*")):
        h.update(str(p.relative_to(path.parent)).encode(errors="surrogateescape"))
        if p.is_file() and not p.is_symlink():
            h.update(p.read_bytes())
    return h.hexdigest()


class Line:
    """One random command line for `command`, built from `files`; outputs go
    into `out` (the working folder of the run) unless the dice say otherwise."""

    def __init__(self, rng, files, out):
        self.rng, self.f, self.out = rng, files, out
        self.args, self.outputs = [], set()

    def coin(self, p):
        return self.rng.random() < p

    def any_file(self):
        return str(self.f[self.rng.choice(sorted(self.f))])

    def file(self, kind, p_valid=0.8):
        return str(self.f[kind]) if self.coin(p_valid) else self.any_file()

    def output(self, name, p_valid=0.85):
        path = str(self.out / name)
        if not self.coin(p_valid):
            path = self.rng.choice([self.any_file(), str(self.out / "no" / name), str(self.out),
                                    "." + name.split(".")[-1], str(self.out / ("x" * 300)), "/proc/" + name])
        self.outputs.add(path)
        return path

    def inputs(self):
        """The files of `files` this line reads (an input also given as an output is still an input)."""
        outputs = list(self.outputs)
        read = set()
        for i, a in enumerate(self.args):
            value = a.split("=", 1)[1] if a.startswith("final=") or a.startswith("x=") else a
            if value in outputs and i > 0 and self.args[i - 1] in ("-o", "--out", "--keypoints-out", "--curve"):
                continue
            read.add(value)
        return [p for p in self.f.values() if str(p) in read]

    def number(self, valid):
        return self.rng.choice(valid) if self.coin(0.7) else self.rng.choice(NUMBERS)

    def option(self, name, value=None, p=0.35):
        if self.coin(p):
            self.args += [name] if value is None else [name, str(value)]

    def junk(self):
        if self.coin(0.1):
            self.args.insert(self.rng.randrange(len(self.args) + 1),
                             self.rng.choice(["--bogus", "-x", "--", "--help", "-", "--threads=2", "extra"]))


def bake(c):
    c.args = ["bake", c.file("audio"), "--instrument", c.rng.choice(["piano", "piano", "violin", "cello", ""])]
    if c.coin(0.3):
        c.args += ["--keypoints", c.file("keypoints")]
    else:
        c.args += ["--model", c.file("model") if c.coin(0.8) else c.file("violin_model")]
    c.option("-o", c.output(c.rng.choice(["o.glb", "o.gltf", "o.fbx"])), p=0.8)
    c.option("--fps", c.number(["24", "25", "29.97", "60"]))
    c.option("--smoothing", c.number(["none", "off", "4", "0.5", "43.2"]))
    c.option("--keypoints-out", c.output("k.npy"))
    c.option("--rig", c.file("rig"))
    c.option("--threads", c.number(["1", "2"]))
    c.option("--reduce-keys", c.number(["0", "0.5", "2", "90"]))  # key options without it are refused
    c.option("--interpolation", c.rng.choice(["bezier", "linear", "step"]), p=0.2)
    c.option("--keys-on", c.rng.choice(["ones", "twos", "threes"]), p=0.2)
    if c.coin(0.1):
        c.args.append("--keep-constant")
    c.option("--jobs", c.number(["1", "2"]), p=0.2)
    if c.coin(0.1):
        c.args.append("--quiet")
    c.option("--bow", c.rng.choice(["sound", "keypoints", "tip", ""]), p=0.2)


def features(c):
    c.args = ["features", c.file("audio")]
    c.option("-o", c.output("f.npy"), p=0.9)
    c.option("--threads", c.number(["1", "2"]))


def info(c):
    c.args = ["info", c.file("audio", 0.6)]


def model(c):
    c.args = ["model", c.rng.choice(["info", "info", "list"]), c.file("model", 0.6)]


def predict(c):
    c.args = ["predict", c.file("audio"), "--model", c.file("model")]
    openpose = c.coin(0.3)
    c.option("--format", "openpose" if openpose else c.rng.choice(["npy", "npy", "csv"]), p=0.6 if openpose else 0.3)
    c.option("-o", c.output("frames" if openpose else "k.npy"), p=0.9)
    c.option("--threads", c.number(["1", "2"]))


def synth(c):
    c.args = ["synth", "--quiet", "--instrument", c.rng.choice(["piano", "violin", "piano", "harp"])]
    if c.coin(0.5):
        c.args += ["--generate", c.number(["1", "2", "3"])]
    else:
        c.args += ["--score", c.file("midi")]
    c.option("--out", c.output("take"), p=0.9)
    c.option("--seed", c.number(["1", "7", "12345"]))
    c.option("--soundfont", c.rng.choice(["/usr/share/sounds/sf2/TimGM6mb.sf2", c.any_file(), "/nope.sf2"]), p=0.2)
    c.option("--jitter", c.number(["0", "2", "10"]))
    c.option("--missing-hands", c.number(["0", "0.1", "1"]))
    c.option("--lead", c.number(["0", "0.5"]))
    c.option("--transpose", c.rng.choice(["-7", "0", "5", "2.5", "30"]), p=0.2)
    c.option("--arrange", c.rng.choice(["alberti", "stride", "waltz", "boogie", ""]), p=0.2)
    c.option("--split", c.rng.choice(["train", "test", "val"]), p=0.2)
    c.option("--vary", p=0.2)
    c.option("--camera", p=0.2)


def dataset(c):
    c.args = ["dataset", "--quiet", c.file("take", 0.85)]
    if c.coin(0.3):
        c.args.append(c.file("take2"))
    c.option("-o", c.output("ds"), p=0.9)
    c.option("--reference", c.file("take2"), p=0.2)
    c.option("--min-confidence", c.number(["0.1", "0.5"]))
    c.option("--max-jump", c.number(["0.1", "1"]))
    c.option("--min-segment", c.number(["0.5", "1"]), p=0.6)
    c.option("--upsample", c.number(["2", "4"]))
    c.option("--split", c.rng.choice(["train", "test", "x"]), p=0.2)
    c.option("--fraction", c.number(["0.5", "1"]))
    c.option("--no-filter", p=0.2)


def train(c):
    c.args = ["train", c.file("dataset", 0.85), "--epochs", c.rng.choice(["1", "1", "2", "0", "x"]), "--quiet",
              "--hidden", c.rng.choice(["8", "4", "0", "5000"]), "--seq-len", c.rng.choice(["20", "1", "60"])]
    c.option("-o", c.output("m.safetensors"), p=0.9)
    c.option("--instrument", c.rng.choice(["piano", "violin", "drums"]), p=0.2)
    c.option("--batch", c.number(["10", "100"]))
    c.option("--lr", c.number(["0.01", "0.002"]))
    c.option("--lr-schedule", c.rng.choice(["constant", "cosine", "step"]), p=0.2)
    c.option("--dropout", c.number(["0", "0.2"]))
    c.option("--pca-k", c.number(["2", "4"]))
    c.option("--pca-variance", c.number(["0.9", "0.5"]), p=0.15)
    c.option("--curve", c.output("curve"), p=0.3)
    c.option("--val-fraction", c.number(["0.2", "0.5"]))
    c.option("--validation", c.rng.choice(["pieces", "chunks", "takes"]), p=0.2)
    c.option("--restart", p=0.2)


def eval_(c):
    c.args = ["eval", "--test", c.file("dataset", 0.85)]
    c.option("--out", c.output("report"), p=0.9)
    c.args.append("final=" + c.file("model", 0.85))
    if c.coin(0.3):
        c.args.append(c.rng.choice(["bad", "=", "x=" + c.any_file()]))
    c.option("--video-seconds", c.number(["1", "2"]), p=0.8)
    c.option("--video-audio", c.file("audio", 0.7), p=0.3)
    c.option("--title", c.rng.choice(["t", "", "--help"]), p=0.2)


def solve_report(c):
    c.args = ["solve-report", "--score", c.file("midi"), "--instrument", c.rng.choice(["piano", "violin", "oboe"]),
              "--seconds", c.number(["2", "3"])]
    c.option("-o", c.output("r.json"), p=0.9)
    c.option("--markdown", c.output("r.md"), p=0.3)
    c.option("--glb", c.output(c.rng.choice(["s.glb", "s.txt"])), p=0.3)
    c.option("--keypoints", c.file("keypoints"), p=0.3)
    c.option("--rig", c.file("rig"), p=0.3)


COMMANDS = [bake, features, info, model, predict, synth, dataset, train, eval_, solve_report]


def check(result, out_folder):
    """What is wrong with one run, or None."""
    if result is None:
        return "did not finish within the time limit (a hang?)"
    if result.returncode not in (0, 1):
        return f"exit status {result.returncode}"
    errors = [line for line in result.stderr.splitlines() if line.startswith("a2b: error") or "internal error" in line]
    if result.returncode == 1:
        if len(errors) != 1 or not errors[0].startswith("a2b: error: "):
            return f"exit 1 without exactly one 'a2b: error:' sentence: {result.stderr[-500:]!r}"
        if "\ufffd" in errors[0]:  # every argument is UTF-8, so the message must be
            return f"a message that is not UTF-8 (garbage?): {errors[0]!r}"
        left = sorted(str(p.relative_to(out_folder)) for p in out_folder.rglob("*"))
        if left:
            return f"exit 1 but left {left[:5]}"
    elif errors:
        return f"exit 0 with an error line: {errors}"
    return None


def fuzz(files, work, seed, runs, seconds, timeout=300, log=None):
    """Runs up to `runs` random command lines (stopping after `seconds`);
    returns (how many ran, [(command line, what went wrong)]). A line may
    write over a file of `files` it does not read (as a user may); the
    folder is restored from a copy before the next line."""
    rng = random.Random(seed)
    inputs = pathlib.Path(os.path.commonpath([str(p) for p in files.values()]))
    pristine = work / "pristine"
    shutil.copytree(inputs, pristine, symlinks=True)
    whole = digest(inputs)
    each = {p: digest(p) if p.exists() else None for p in files.values()}
    failures, start, done = [], time.monotonic(), 0
    env = dict(os.environ, A2B_ROOT=str(ROOT))
    for _ in range(runs):
        if time.monotonic() - start > seconds:
            break
        out = work / f"run{done}"
        out.mkdir(parents=True)
        line = Line(rng, files, out)
        rng.choice(COMMANDS)(line)
        line.junk()
        try:
            result = subprocess.run([str(CLI), *line.args], capture_output=True, text=True, errors="replace", cwd=out, env=env,
                                    timeout=timeout)
        except subprocess.TimeoutExpired:
            result = None
        done += 1
        problem = check(result, out)
        changed = [p.name for p in line.inputs() if (digest(p) if p.exists() else None) != each[p]]
        if changed:
            problem = (problem + "; " if problem else "") + f"the input(s) {changed} changed"
        if digest(inputs) != whole:
            shutil.rmtree(inputs)
            shutil.copytree(pristine, inputs, symlinks=True)
        if problem:
            failures.append((line.args, problem))
        if log:
            print(f"{'FAIL' if problem else 'ok  '} {result.returncode if result else '-'} {' '.join(line.args)}",
                  file=log)
        shutil.rmtree(out, ignore_errors=True)
    return done, failures


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--runs", type=int, default=100000)
    ap.add_argument("--seconds", type=float, default=600)
    ap.add_argument("--work", type=pathlib.Path, default=pathlib.Path("/tmp/a2b-cli-fuzz"))
    args = ap.parse_args()
    sys.path.insert(0, str(ADDON_STAGE))
    import _a2b

    shutil.rmtree(args.work, ignore_errors=True)
    files = make_inputs(args.work / "inputs", _a2b)
    done, failures = fuzz(files, args.work / "runs", args.seed, args.runs, args.seconds, log=sys.stdout)
    print(f"{done} command lines, {len(failures)} failed")
    for line, problem in failures:
        print(f"  {problem}: a2b {' '.join(line)}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
