"""Independent check of a `labelmesh batch` output folder.

    check_batch_summary.py OUTDIR

Reads OUTDIR/summary.csv with the csv module and, for every row marked ok, counts the triangles
of OUTDIR/<case>/surface.vtp with VTK and the tets of OUTDIR/<case>/tets.vtu with meshio, and
compares them with the row. Parses OUTDIR/summary.html with html.parser: one table row per case,
failed rows marked, every link pointing to a file that exists, nothing loaded from elsewhere
(no external src/href, no <link>). Prints a JSON object {case: {status, exit_code, message}} on
success; on the first disagreement prints it on stderr and exits 1.
"""

import csv
import html.parser
import json
import os
import sys
import urllib.parse

REQUIRED = ["case", "input", "status", "exit_code", "message", "triangles", "tets", "seconds"]


def fail(msg):
    print("check_batch_summary: " + msg, file=sys.stderr)
    sys.exit(1)


def vtp_triangles(path):
    import vtk
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    polys = r.GetOutput().GetPolys()
    return polys.GetNumberOfCells()


def vtu_tets(path):
    import meshio
    m = meshio.read(path)
    return sum(len(c.data) for c in m.cells if c.type == "tetra")


class Page(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.rows = []  # (class, [cell texts], [hrefs])
        self.external = []
        self._row = None
        self._cell = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "link":
            self.external.append("<link>")
        for key in ("src", "href"):
            v = a.get(key)
            if v and (urllib.parse.urlparse(v).scheme or v.startswith("//")):
                self.external.append(v)
        if tag == "tr" and self._in_body:
            self._row = (a.get("class", ""), [], [])
        elif tag == "td" and self._row is not None:
            self._cell = ""
        elif tag == "a" and self._row is not None and "href" in a:
            self._row[2].append(a["href"])
        elif tag == "tbody":
            self._in_body = True

    _in_body = False

    def handle_endtag(self, tag):
        if tag == "td" and self._row is not None:
            self._row[1].append(self._cell.strip())
            self._cell = None
        elif tag == "tr" and self._row is not None:
            self.rows.append(self._row)
            self._row = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data


def main():
    if len(sys.argv) != 2:
        fail("usage: check_batch_summary.py OUTDIR")
    out = sys.argv[1]
    with open(os.path.join(out, "summary.csv"), newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in REQUIRED if c not in (reader.fieldnames or [])]
        if missing:
            fail(f"summary.csv lacks the columns {missing}")
        rows = list(reader)
    result = {}
    for r in rows:
        case = r["case"]
        if case in result:
            fail(f"case {case} appears twice")
        if r["status"] not in ("ok", "failed"):
            fail(f"{case}: status '{r['status']}'")
        folder = os.path.join(out, case)
        if r["status"] == "ok":
            if r["exit_code"] != "0" or r["message"]:
                fail(f"{case}: ok with exit code {r['exit_code']} / message '{r['message']}'")
            tri = vtp_triangles(os.path.join(folder, "surface.vtp"))
            if int(r["triangles"]) != tri:
                fail(f"{case}: summary says {r['triangles']} triangles, surface.vtp has {tri}")
            if os.path.exists(os.path.join(folder, "tets.vtu")):
                tets = vtu_tets(os.path.join(folder, "tets.vtu"))
                if int(r["tets"]) != tets:
                    fail(f"{case}: summary says {r['tets']} tets, tets.vtu has {tets}")
            if not float(r["seconds"]) > 0:
                fail(f"{case}: seconds '{r['seconds']}'")
        else:
            if not r["exit_code"].isdigit() or int(r["exit_code"]) == 0:
                fail(f"{case}: failed with exit code '{r['exit_code']}'")
            if not r["message"]:
                fail(f"{case}: failed without a message")
            if os.path.exists(os.path.join(folder, "report.json")):
                fail(f"{case}: failed but {folder}/report.json exists")
        result[case] = {"status": r["status"], "exit_code": int(r["exit_code"]), "message": r["message"],
                        "input": r["input"]}

    page = Page()
    with open(os.path.join(out, "summary.html"), encoding="utf-8") as f:
        page.feed(f.read())
    if page.external:
        fail(f"summary.html loads from elsewhere: {page.external}")
    if len(page.rows) != len(rows):
        fail(f"summary.html has {len(page.rows)} rows for {len(rows)} cases")
    for cls, cells, hrefs in page.rows:
        case = cells[0]
        if case not in result:
            fail(f"summary.html lists unknown case {case}")
        if cls != result[case]["status"]:
            fail(f"summary.html row of {case} has class '{cls}', status is {result[case]['status']}")
        for h in hrefs:
            target = os.path.join(out, urllib.parse.unquote(h))
            if not os.path.isfile(target):
                fail(f"summary.html links {h}, which does not exist")
        wanted = "report.json" if result[case]["status"] == "ok" else "labelmesh.log"
        if not any(h.endswith(case + "/" + wanted) or h == urllib.parse.quote(case + "/" + wanted) for h in hrefs):
            fail(f"summary.html row of {case} does not link its {wanted}")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
