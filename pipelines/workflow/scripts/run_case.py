"""Runs `labelmesh mesh` on one case of the cohort workflow and records how it went.

    run_case.py --labelmesh BIN --input IN --outdir DIR --log LOG --status STATUS
                [--cwd DIR] [--threads N] -- [mesh options...]

labelmesh's stdout and stderr go to LOG; STATUS (JSON) gets the exit code, labelmesh's error
line and the wall time. Both are Snakemake logs, so they survive a failed job, while the rule's
output (DIR/report.json, written by labelmesh only on success) does not: a failed case is
therefore run again next time and a successful one is not. The exit code is labelmesh's, so
Snakemake marks the job failed and, with --keep-going, goes on with the other cases.
"""

import argparse
import json
import os
import subprocess
import sys
import time


def error_message(log_text, code):
    """labelmesh's own error line ("labelmesh: error: ..."), else the last line of its output."""
    lines = [l.strip() for l in log_text.splitlines() if l.strip()]
    prefix = "labelmesh: error: "
    for l in reversed(lines):
        if l.startswith(prefix):
            return l[len(prefix):]
    if code < 0:
        return f"killed by signal {-code}"
    return lines[-1] if lines else f"exit code {code}, no message"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--labelmesh", required=True)
    ap.add_argument("--input", required=True)
    ap.add_argument("--outdir", required=True)
    ap.add_argument("--log", required=True)
    ap.add_argument("--status", required=True)
    ap.add_argument("--cwd", default=None, help="folder labelmesh runs in (relative paths in mesh options)")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("options", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    options = a.options[1:] if a.options[:1] == ["--"] else a.options
    outdir = os.path.abspath(a.outdir)
    cmd = [a.labelmesh, "mesh", a.input, "-o", outdir] + options
    if a.threads is not None:
        cmd += ["--threads", str(a.threads)]  # last, so the declared resource wins
    for p in (a.log, a.status):
        os.makedirs(os.path.dirname(os.path.abspath(p)), exist_ok=True)
    t0 = time.monotonic()
    with open(a.log, "w", encoding="utf-8") as log:
        log.write("$ " + " ".join(cmd) + "\n")
        log.flush()
        try:
            code = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, cwd=a.cwd).returncode
            started = True
        except OSError as e:
            log.write(f"labelmesh: error: cannot run {a.labelmesh}: {e.strerror}\n")
            code, started = 127, False
    seconds = time.monotonic() - t0
    with open(a.log, encoding="utf-8", errors="replace") as f:
        text = f.read()
    message = ""
    if code == 0 and not os.path.isfile(os.path.join(outdir, "report.json")):
        code, message = 1, "labelmesh exited 0 but wrote no report.json"
    elif code != 0:
        message = error_message(text.split("\n", 1)[1] if started else text, code)
    status = {"input": a.input, "exit_code": code, "message": message, "seconds": round(seconds, 3),
              "command": cmd}
    tmp = a.status + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(status, f, indent=2)
        f.write("\n")
    os.replace(tmp, a.status)
    # A signal is reported as 128+N, as a shell would.
    return code if code >= 0 else 128 - code


if __name__ == "__main__":
    sys.exit(main())
