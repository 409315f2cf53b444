"""What the studies of docs/validation.md (convergence.py, onset.py, closed_die.py) share: their
command line and their powdem-compact jobs run through GNU parallel, each skipped when its
result already exists."""
import argparse
import shlex
import shutil
import subprocess
import sys
from pathlib import Path


def arguments(doc, default_out, extra=()):
    """--exe, --out, --jobs, --quick (and the flags in extra); exits when GNU parallel is missing."""
    p = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--exe", default="build/bin/powdem-compact")
    p.add_argument("--out", default=default_out)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--quick", action="store_true")
    for flag in extra:
        p.add_argument(flag, action="store_true")
    a = p.parse_args()
    if shutil.which("parallel") is None:
        sys.exit(f"{Path(sys.argv[0]).name}: GNU parallel is not installed (Debian: apt-get install parallel)")
    a.out = Path(a.out).resolve()
    (a.out / "runs").mkdir(parents=True, exist_ok=True)
    a.exe = str(Path(a.exe).resolve())
    return a


def job_line(cmd, log, done):
    """A shell line that runs cmd (logging to log) unless the file done exists."""
    q = shlex.quote
    return f"test -f {q(str(done))} || " + " ".join(q(str(c)) for c in cmd) + f" > {q(str(log))} 2>&1"


def run_parallel(lines, path, jobs):
    """Writes the job lines to path and runs them with GNU parallel (joblog beside it); its exit status."""
    path.write_text("".join(line + "\n" for line in lines))
    return subprocess.run(["parallel", "--will-cite", "--jobs", str(jobs), "--joblog", str(path.with_suffix(".log")), "::::",
                           str(path)]).returncode


def write_tables(out, name, rows, markdown):
    """out/name.csv (the rows, keys as columns) and out/name.md (the markdown lines, also printed)."""
    import csv
    with open(out / f"{name}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    (out / f"{name}.md").write_text("\n".join(markdown) + "\n")
    print("\n".join(markdown))
