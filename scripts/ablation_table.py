#!/usr/bin/env python3
"""The ablation table of one instrument from the `a2b eval` reports of its rows.

    /usr/bin/python3 scripts/ablation_table.py --instrument piano --out docs/eval/piano/ablation.md \
        --intro TEXT NAME=REPORT_DIR...

Each REPORT_DIR holds the report.md that `a2b eval` wrote with that row's model
as the final one (scripts/eval_report.sh runs them); the table takes every
number from those reports' summary and test-error tables, so it says nothing
a2b eval did not measure. Written through a temporary file and a rename.

--keep-rows-of TABLE keeps the rows of an earlier table (the committed one)
whose reports are not at hand: every row of it but its final model's and
those named again here follows this run's rows, in its order. Why: a row's
report lives in the work folder of the machine that trained it, and a table
regenerated elsewhere would otherwise drop every earlier session's rows.
"""
import argparse
import os
import re
import sys

CHECKS = {  # summary row of a2b eval -> column of the table
    "test error / stronger baseline": "x stronger baseline",
    "right wrist correlation": "wrist r right",
    "left wrist correlation": "wrist r left",
    "onsets within one key width": "onsets within 1 key",
    "bow-change F1": "bow-change F1",  # reports before session 7
    "bow-change F1 (the model's right wrist)": "bow-change F1",
    "bow-change F1 (the bake's bow, planned from the sound)": "planned bow F1",
    "jerk ratio": "jerk ratio",
    "Fig. 7: worst noise / music spread": "Fig. 7 noise / music",
}


def read_report(path):
    """The summary checks, the final model's error and its 'trained with' cell."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    values = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 2 and cells[0] in CHECKS and CHECKS[cells[0]] not in values:  # the summary comes first
            values[CHECKS[cells[0]]] = cells[1]
        if len(cells) >= 7 and cells[0] == "final":
            values["error, px"] = cells[1]
            values["trained with"] = cells[5]
    m = re.search(r"peak (-?[0-9.]+) ms", text)
    if m:
        values["sync peak"] = m.group(1) + " ms"
    if "error, px" not in values:
        sys.exit(f"ablation_table.py: {path} has no final model's row: is it an a2b eval report?")
    return values


def kept_rows(table, header, names):
    """The rows of an earlier table but its final model's and those in names;
    it must have this table's columns."""
    with open(table, encoding="utf-8") as f:
        text = f.read().splitlines()
    if header not in text:
        sys.exit(f"ablation_table.py: {table}: its columns are not this table's ({header}); "
                 "merge it by hand or leave out --keep-rows-of")
    rows = text[text.index(header) + 2:]
    kept = []
    for line in rows:
        if not line.startswith("| "):
            break
        name = line[2:].split(" | ", 1)[0]
        if not name.startswith("final") and name not in names:
            kept.append(line)
    return kept


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instrument", required=True, choices=["piano", "violin"])
    ap.add_argument("--out", required=True)
    ap.add_argument("--intro", default="")
    ap.add_argument("--keep-rows-of", metavar="TABLE", help="an earlier table whose other rows are kept")
    ap.add_argument("rows", nargs="+", metavar="NAME=REPORT_DIR")
    a = ap.parse_args()
    score_columns = ["onsets within 1 key"] if a.instrument == "piano" else ["bow-change F1", "planned bow F1"]
    columns = ["error, px", "x stronger baseline", "wrist r right", "wrist r left", *score_columns, "jerk ratio",
               "Fig. 7 noise / music", "sync peak", "trained with"]
    lines = [f"# a2b {a.instrument}: the ablation rows on real music", "", a.intro, "",
             "| row | " + " | ".join(columns) + " |", "|---|" + "---:|" * (len(columns) - 1) + "---|"]
    for spec in a.rows:
        name, sep, folder = spec.partition("=")
        if not sep:
            sys.exit(f"ablation_table.py: '{spec}' is not NAME=REPORT_DIR")
        report = os.path.join(folder, "report.md")
        if not os.path.isfile(report):
            sys.exit(f"ablation_table.py: {report}: no such file")
        v = read_report(report)
        lines.append(f"| {name} | " + " | ".join(v.get(c, "n/a") for c in columns) + " |")
    if a.keep_rows_of:
        lines += kept_rows(a.keep_rows_of, lines[4], {spec.partition("=")[0] for spec in a.rows})
    tmp = a.out + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, a.out)


if __name__ == "__main__":
    main()
