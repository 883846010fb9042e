"""The README's pictures (docs/img/) match the code: scripts/make_pictures.py
regenerates every one of them — Workbench renders in Debian's Blender, the UI
screenshot, stills of the eval video — and they must equal the committed
files up to rendering noise. The README shows each with the command that made
it, and each stays small enough for a repository."""
import os
import subprocess
import sys

from a2b_paths import BUILD, ROOT

SCRIPT = ROOT / "scripts" / "make_pictures.py"
MAX_BYTES = 300_000


def listed_pictures():
    proc = subprocess.run([sys.executable, str(SCRIPT), "--list"], capture_output=True, text=True, check=True)
    return [line.split("\t", 1) for line in proc.stdout.splitlines()]


def test_readme_shows_every_picture_with_its_command():
    readme = (ROOT / "README.md").read_text()
    pictures = listed_pictures()
    assert len(pictures) == 6
    for path, command in pictures:
        assert f"]({path})" in readme, f"README.md does not show {path}"
        assert command in readme, f"README.md does not give the command that makes {path}: {command}"
        size = (ROOT / path).stat().st_size
        assert size <= MAX_BYTES, f"{path} is {size} bytes (at most {MAX_BYTES})"
    assert "bash scripts/dev pictures" in readme


def test_regenerated_pictures_equal_the_committed_ones():
    proc = subprocess.run([sys.executable, str(SCRIPT), "--check"], capture_output=True, text=True, timeout=1200,
                          env={**os.environ, "A2B_BUILD": str(BUILD)})
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
