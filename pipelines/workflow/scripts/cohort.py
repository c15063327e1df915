"""Cohort bookkeeping for the labelmesh Snakemake workflow: which cases a list of inputs holds,
and the cohort summary (summary.csv, summary.json, summary.html) written from each case's files.

Used by the Snakefile (imported) and by `labelmesh batch` (run as a script):
    python3 -B cohort.py cases BASE_DIR INPUT...    # prints "case<TAB>input" per case, exit 2 on bad input
    python3 -B cohort.py summary CONFIG.json OUTDIR # writes the summary from what is on disk

A case's state is read from its folder only, never from Snakemake's memory, so the summary is
the same whether it is written by the workflow's onsuccess/onerror handlers or by hand:
  OUTDIR/<case>/report.json         exists only when labelmesh succeeded (the rule's output)
  OUTDIR/<case>/batch_status.json   the last attempt: exit code, error message, seconds (a log)
  OUTDIR/<case>/labelmesh.log       labelmesh's stdout and stderr (a log)
"""

import csv
import html
import json
import os
import re
import sys
import urllib.parse

# Label image suffixes, longest first (the case name is the file name without them).
LABEL_SUFFIXES = (".seg.nrrd", ".nii.gz", ".nii", ".nrrd", ".nhdr", ".mha", ".mhd")
# Names in OUTDIR that are not case folders.
RESERVED = {"summary.csv", "summary.json", "summary.html"}
SUMMARY_COLUMNS = ["case", "input", "status", "exit_code", "message", "triangles", "tets", "seconds", "report"]


class InputError(Exception):
    """A bad list of inputs: the message names the input and the problem."""


def _is_label_image(name):
    low = name.lower()
    return any(low.endswith(s) for s in LABEL_SUFFIXES)


def case_name(path):
    """File name without its label-image suffix, reduced to characters safe in a folder name."""
    name = os.path.basename(os.path.normpath(path))
    low = name.lower()
    for s in LABEL_SUFFIXES:
        if low.endswith(s):
            name = name[: -len(s)]
            break
    name = re.sub(r"[^A-Za-z0-9._+-]", "_", name).lstrip(".-")
    return name or "case"


def _read_csv(path):
    """Rows (case or None, input) of a CSV with a header holding the columns `case` and `input`.
    Relative inputs are relative to the CSV's folder."""
    base = os.path.dirname(os.path.abspath(path))
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:
            reader = csv.DictReader(f)
            fields = [c.strip() for c in (reader.fieldnames or [])]
            if "input" not in fields:
                raise InputError(f"{path}: the CSV needs a header with the columns case,input")
            rows = []
            for n, row in enumerate(reader, start=2):
                row = {(k or "").strip(): (v or "").strip() for k, v in row.items()}
                if not row.get("input"):
                    if not any(row.values()):
                        continue  # blank line
                    raise InputError(f"{path}: line {n}: empty input")
                case = row.get("case") or None
                if case is not None and (case in RESERVED or case != case_name(case) or case in (".", "..")):
                    raise InputError(f"{path}: line {n}: case '{case}' is not a usable folder name "
                                     "(letters, digits and ._+- only, not summary.*)")
                rows.append((case, os.path.join(base, row["input"])))
            return rows
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror}")
    except csv.Error as e:
        raise InputError(f"{path}: not a valid CSV: {e}")


def collect_cases(inputs, base_dir="."):
    """[(case, absolute input path)] for a list of inputs: label image files, folders (every label
    image directly inside, sorted by name) or .csv files (columns case,input). Relative inputs are
    relative to base_dir. Case names are made unique by appending _2, _3, ... in input order;
    names given in a CSV are kept and must be unique."""
    if isinstance(inputs, str):
        inputs = [inputs]
    entries = []  # (explicit case or None, path)
    for raw in inputs:
        path = raw if os.path.isabs(raw) else os.path.join(base_dir, raw)
        path = os.path.normpath(path)
        if os.path.isdir(path):
            names = sorted(n for n in os.listdir(path)
                           if _is_label_image(n) and os.path.isfile(os.path.join(path, n)))
            if not names:
                raise InputError(f"{raw}: the folder holds no label image ({', '.join(LABEL_SUFFIXES)})")
            entries += [(None, os.path.join(path, n)) for n in names]
        elif os.path.isfile(path) and path.lower().endswith(".csv"):
            rows = _read_csv(path)
            if not rows:
                raise InputError(f"{raw}: the CSV lists no case")
            entries += rows
        elif os.path.exists(path):
            entries.append((None, path))
        else:
            raise InputError(f"{raw}: no such file or folder")
    if not entries:
        raise InputError("no input given")
    taken = set()
    explicit = [c for c, _ in entries if c is not None]
    for c in explicit:
        if c in taken:
            raise InputError(f"case '{c}' is listed twice")
        taken.add(c)
    cases = []
    for c, p in entries:
        if c is None:
            stem = case_name(p)
            if stem in RESERVED:
                stem = "case_" + stem
            c, k = stem, 2
            while c in taken:
                c, k = f"{stem}_{k}", k + 1
            taken.add(c)
        cases.append((c, p))
    return cases


def cases_from_config(config):
    inputs = config.get("inputs", config.get("input"))
    if not inputs:
        raise InputError("no input given (config key 'inputs': files, folders or .csv files)")
    return collect_cases(inputs, config.get("base_dir", "."))


def _read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def case_row(outdir, case, input_path):
    """One summary row, from the case folder's files only."""
    folder = os.path.join(outdir, case)
    report = _read_json(os.path.join(folder, "report.json"))
    status = _read_json(os.path.join(folder, "batch_status.json")) or {}
    row = {"case": case, "input": input_path, "status": "failed", "exit_code": "", "message": "",
           "triangles": "", "tets": "", "seconds": "", "report": ""}
    if report is not None:
        row["status"] = "ok"
        row["exit_code"] = 0
        row["triangles"] = report.get("surface", {}).get("triangles", "")
        row["tets"] = report.get("tets", {}).get("count", "")  # absent with --no-tets
        total = report.get("timing_seconds", {}).get("total")
        row["seconds"] = round(total, 3) if isinstance(total, (int, float)) else ""
        row["report"] = f"{case}/report.json"
    elif status:
        row["exit_code"] = status.get("exit_code", "")
        row["message"] = status.get("message", "")
        sec = status.get("seconds")
        row["seconds"] = round(sec, 3) if isinstance(sec, (int, float)) else ""
        if os.path.exists(os.path.join(folder, "report.failed.json")):
            row["report"] = f"{case}/report.failed.json"
    elif os.path.isdir(folder):
        row["message"] = "the job ended without a status record (killed, out of memory or time?)"
    else:
        row["message"] = "not run"
    return row


def _write_atomic(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8", newline="") as f:
        f.write(text)
    os.replace(tmp, path)


def write_summary(outdir, cases, run_id=""):
    """Writes OUTDIR/summary.csv, summary.json and summary.html; returns the rows."""
    rows = [case_row(outdir, c, p) for c, p in cases]
    import io
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=SUMMARY_COLUMNS, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    _write_atomic(os.path.join(outdir, "summary.csv"), buf.getvalue())
    ok = sum(r["status"] == "ok" for r in rows)
    doc = {"run_id": run_id, "cases": len(rows), "ok": ok, "failed": len(rows) - ok, "rows": rows}
    _write_atomic(os.path.join(outdir, "summary.json"), json.dumps(doc, indent=2) + "\n")
    _write_atomic(os.path.join(outdir, "summary.html"), summary_html(outdir, rows))
    return rows


def _href(path):
    return urllib.parse.quote(path)


_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>labelmesh cohort: {title}</title>
<style>
body {{ font-family: system-ui, sans-serif; margin: 1.5em; color: #222; }}
table {{ border-collapse: collapse; font-size: 0.9em; }}
th, td {{ border: 1px solid #ccc; padding: 0.3em 0.6em; text-align: left; vertical-align: top; }}
th {{ background: #eee; cursor: pointer; user-select: none; }}
th.asc::after {{ content: " \\25B2"; }} th.desc::after {{ content: " \\25BC"; }}
td.num {{ text-align: right; font-variant-numeric: tabular-nums; }}
tr.failed td {{ background: #fde2e1; }}
tr.failed td.status {{ color: #a40000; font-weight: bold; }}
tr.ok td.status {{ color: #1a7f37; }}
.summary {{ font-size: 1.1em; margin-bottom: 1em; }}
</style></head><body>
<h1>labelmesh cohort</h1>
<p class="summary">{n} cases: <b>{ok} ok</b>, <b{failed_style}>{failed} failed</b>.
Click a column header to sort.</p>
<table id="cases"><thead><tr>{head}</tr></thead><tbody>
{body}
</tbody></table>
<script>
(function () {{
  var table = document.getElementById("cases");
  var heads = table.tHead.rows[0].cells;
  function key(cell, numeric) {{
    var t = cell.getAttribute("data-sort") || cell.textContent;
    if (!numeric) return t.toLowerCase();
    var v = parseFloat(t);
    return isNaN(v) ? -Infinity : v;
  }}
  Array.prototype.forEach.call(heads, function (th, col) {{
    th.addEventListener("click", function () {{
      var numeric = th.getAttribute("data-type") === "num";
      var asc = !th.classList.contains("asc");
      Array.prototype.forEach.call(heads, function (h) {{ h.classList.remove("asc", "desc"); }});
      th.classList.add(asc ? "asc" : "desc");
      var body = table.tBodies[0];
      var rows = Array.prototype.slice.call(body.rows);
      rows.sort(function (a, b) {{
        var x = key(a.cells[col], numeric), y = key(b.cells[col], numeric);
        return (x < y ? -1 : x > y ? 1 : 0) * (asc ? 1 : -1);
      }});
      rows.forEach(function (r) {{ body.appendChild(r); }});
    }});
  }});
}})();
</script>
</body></html>
"""


def summary_html(outdir, rows):
    """The cohort page: one self-contained file (inline style and script, no network), one row
    per case, sortable columns, failed rows highlighted, links to each case's reports and log."""
    cols = [("case", "text"), ("status", "text"), ("exit code", "num"), ("message", "text"),
            ("triangles", "num"), ("tets", "num"), ("seconds", "num"), ("input", "text"), ("files", "text")]
    head = "".join(f'<th data-type="{t}">{html.escape(c)}</th>' for c, t in cols)
    lines = []
    for r in rows:
        case = r["case"]
        links = []
        for name in ("report.html", "report.json", "report.failed.json", "labelmesh.log"):
            if os.path.exists(os.path.join(outdir, case, name)):
                links.append(f'<a href="{_href(case + "/" + name)}">{html.escape(name)}</a>')
        first = (f'<a href="{_href(case + "/report.html")}">{html.escape(case)}</a>'
                 if os.path.exists(os.path.join(outdir, case, "report.html")) else html.escape(case))
        cells = [
            f"<td>{first}</td>",
            f'<td class="status">{html.escape(r["status"])}</td>',
            f'<td class="num">{html.escape(str(r["exit_code"]))}</td>',
            f"<td>{html.escape(str(r['message']))}</td>",
            f'<td class="num">{html.escape(str(r["triangles"]))}</td>',
            f'<td class="num">{html.escape(str(r["tets"]))}</td>',
            f'<td class="num">{html.escape(str(r["seconds"]))}</td>',
            f"<td>{html.escape(r['input'])}</td>",
            f"<td>{' '.join(links)}</td>",
        ]
        lines.append(f'<tr class="{html.escape(r["status"])}">' + "".join(cells) + "</tr>")
    ok = sum(r["status"] == "ok" for r in rows)
    failed = len(rows) - ok
    return _PAGE.format(title=html.escape(os.path.basename(os.path.abspath(outdir))), n=len(rows), ok=ok,
                        failed=failed, failed_style=' style="color:#a40000"' if failed else "",
                        head=head, body="\n".join(lines))


def _main(argv):
    usage = "usage: cohort.py cases BASE_DIR INPUT... | cohort.py summary CONFIG.json OUTDIR"
    if len(argv) >= 4 and argv[1] == "cases":
        try:
            cases = collect_cases(argv[3:], argv[2])
        except InputError as e:
            print(e, file=sys.stderr)
            return 2
        for c, p in cases:
            print(f"{c}\t{p}")
        return 0
    if len(argv) == 4 and argv[1] == "summary":
        config = _read_json(argv[2])
        if not isinstance(config, dict):
            print(f"{argv[2]}: cannot read the config (JSON object expected)", file=sys.stderr)
            return 2
        try:
            cases = cases_from_config(config)
        except InputError as e:
            print(e, file=sys.stderr)
            return 2
        write_summary(argv[3], cases, str(config.get("run_id", "")))
        return 0
    print(usage, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(_main(sys.argv))
