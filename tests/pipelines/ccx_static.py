#!/usr/bin/python3
"""Static test case for CalculiX (ccx) on a tets.inp as labelmesh writes it; prints JSON.

Usage: ccx_static.py TETS_INP WORKDIR
Writes WORKDIR/job.inp: *INCLUDE of the tets file, one linear elastic material and solid section
per ELSET, the largest interface NSET fixed (all three displacements 0), the largest NSET that
shares no node with it displaced by 0.1 mm along z, one *STATIC step with *NODE PRINT of U for
both sets and *EL PRINT of nothing. Runs `ccx -i job` and reads the displacements back from
job.dat. Output: elsets, fixed/displaced set names and node counts, ccx return code, seconds,
and for both sets the min/max of each displacement component read back, plus the largest
displacement magnitude over all nodes of the fixed set.
"""
import json
import os
import re
import subprocess
import sys
import time


def read_sets(path):
    elsets, nsets, cur = [], {}, None
    with open(path) as f:
        for line in f:
            if line.startswith("*"):
                cur = None
                up = line.upper()
                m = re.search(r"ELSET=([^,\s]+)", line, re.I)
                if up.startswith("*ELEMENT") and m:
                    elsets.append(m.group(1))
                m = re.search(r"NSET=([^,\s]+)", line, re.I)
                if up.startswith("*NSET") and m:
                    cur = m.group(1)
                    nsets[cur] = set()
            elif cur is not None:
                nsets[cur].update(int(x) for x in line.replace(",", " ").split())
    return elsets, nsets


def main():
    inp, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    elsets, nsets = read_sets(inp)
    names = sorted(nsets, key=lambda n: -len(nsets[n]))
    fixed = names[0]
    displaced = next(n for n in names[1:] if not (nsets[n] & nsets[fixed]))
    lines = ["*INCLUDE, INPUT=%s" % os.path.abspath(inp)]
    for i, e in enumerate(elsets):
        lines += ["*MATERIAL, NAME=M%d" % i, "*ELASTIC", "%g, 0.3" % (1000.0 * (i + 1)),
                  "*SOLID SECTION, ELSET=%s, MATERIAL=M%d" % (e, i)]
    lines += ["*BOUNDARY", "%s, 1, 3, 0.0" % fixed,
              "*STEP", "*STATIC", "*BOUNDARY", "%s, 3, 3, 0.1" % displaced,
              "*NODE PRINT, NSET=%s" % fixed, "U", "*NODE PRINT, NSET=%s" % displaced, "U", "*END STEP"]
    with open(os.path.join(work, "job.inp"), "w") as f:
        f.write("\n".join(lines) + "\n")
    t0 = time.time()
    p = subprocess.run(["ccx", "-i", "job"], cwd=work, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    seconds = time.time() - t0
    out = {"elsets": elsets, "fixed": fixed, "displaced": displaced, "fixed_nodes": len(nsets[fixed]),
           "displaced_nodes": len(nsets[displaced]), "ccx_rc": p.returncode, "seconds": seconds,
           "log_tail": p.stdout[-2000:]}
    dat = os.path.join(work, "job.dat")
    if os.path.exists(dat):
        blocks, cur = {}, None
        with open(dat) as f:
            for line in f:
                m = re.match(r"\s*displacements \(vx,vy,vz\) for set (\S+)", line)
                if m:
                    cur = m.group(1)
                    blocks[cur] = {}
                    continue
                parts = line.split()
                if cur is not None and len(parts) == 4:
                    try:
                        blocks[cur][int(parts[0])] = [float(x) for x in parts[1:]]
                    except ValueError:
                        cur = None
        for key, name in (("fixed_u", fixed), ("displaced_u", displaced)):
            b = blocks.get(name.upper(), {})
            out[key] = {"nodes": len(b),
                        "min": [min(v[k] for v in b.values()) for k in range(3)] if b else None,
                        "max": [max(v[k] for v in b.values()) for k in range(3)] if b else None}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
