"""scripts/ablation_table.py: rows from a2b eval reports, and --keep-rows-of
keeping an earlier table's rows whose reports are gone."""
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "ablation_table.py")


def write_report(folder, error, ratio, setting):
    """The lines of an a2b eval report that the table reads."""
    os.makedirs(folder)
    with open(os.path.join(folder, "report.md"), "w", encoding="utf-8") as f:
        f.write(f"| test error / stronger baseline | {ratio} | <= 0.70 | **not met** |\n"
                "| right wrist correlation | 0.60 | >= 0.70 | **not met** |\n"
                f"| final | {error} | {ratio} | 0.67 | 0.58 | {setting} | `m.safetensors` |\n"
                "sync peak -31 ms\n")


def table(tmp_path, out, *rows, keep=None):
    args = [sys.executable, SCRIPT, "--instrument", "piano", "--out", str(out), "--intro", "intro"]
    if keep:
        args += ["--keep-rows-of", str(keep)]
    return subprocess.run(args + [f"{n}={tmp_path / d}" for n, d in rows], capture_output=True, text=True)


def row_names(path):
    lines = path.read_text(encoding="utf-8").splitlines()
    return [line[2:].split(" | ", 1)[0] for line in lines if line.startswith("| ") and not line.startswith("| row ")]


def test_rows_come_from_the_reports_and_an_earlier_tables_rows_are_kept(tmp_path):
    write_report(tmp_path / "final", "28.41", "0.77", "k 15; epoch 49")
    write_report(tmp_path / "old_a", "30.00", "0.82", "k 15; epoch 30")
    write_report(tmp_path / "old_b", "31.00", "0.84", "k 15; epoch 31")
    earlier = tmp_path / "earlier.md"
    r = table(tmp_path, earlier, ("final (m)", "final"), ("row_a", "old_a"), ("row_b", "old_b"))
    assert r.returncode == 0, r.stderr
    assert row_names(earlier) == ["final (m)", "row_a", "row_b"]
    assert "| row_a | 30.00 | 0.82 |" in earlier.read_text(encoding="utf-8")

    # Later, elsewhere: row_a's report is gone, row_b is measured again, row_c is new.
    write_report(tmp_path / "new_b", "29.50", "0.80", "k 15; epoch 40")
    write_report(tmp_path / "new_c", "29.00", "0.79", "k 15; epoch 41")
    now = tmp_path / "now.md"
    r = table(tmp_path, now, ("final (m)", "final"), ("row_c", "new_c"), ("row_b", "new_b"), keep=earlier)
    assert r.returncode == 0, r.stderr
    assert row_names(now) == ["final (m)", "row_c", "row_b", "row_a"]
    text = now.read_text(encoding="utf-8")
    assert "| row_b | 29.50 |" in text and "| row_b | 31.00 |" not in text
    assert "| row_a | 30.00 | 0.82 |" in text


def test_an_earlier_table_of_other_columns_is_refused(tmp_path):
    write_report(tmp_path / "final", "28.41", "0.77", "k 15; epoch 49")
    earlier = tmp_path / "earlier.md"
    earlier.write_text("| row | error, px |\n|---|---:|\n| row_a | 30.00 |\n", encoding="utf-8")
    out = tmp_path / "out.md"
    r = table(tmp_path, out, ("final (m)", "final"), keep=earlier)
    assert r.returncode != 0
    assert "earlier.md: its columns are not this table's" in r.stderr
    assert not out.exists()
