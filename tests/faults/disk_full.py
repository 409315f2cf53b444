#!/usr/bin/python3
"""Disk-full test of powdem-compact (CTest labels faults, unit):

    disk_full.py --exe powdem-compact --dir SCRATCH

Makes the writes of one output file after another fail and checks that the run then fails
cleanly: exit code 1, a message naming the file it could not write, no 0-byte or cut
summary.json / history.csv / scene.toml / checkpoint.ckpt, no temporary left behind, no
summary.json at all (a summary marks a finished run), an earlier complete checkpoint untouched,
and the folder still usable: restarted without the fault (--resume from its checkpoint, else
--force) the run finishes with the uninterrupted run's summary and history.

The fault is a file-size limit (RLIMIT_FSIZE) set in the child before it runs the tool, with
SIGXFSZ ignored so that a write past the limit fails with EFBIG instead of killing the process.
The limit applies to each file on its own, so each case picks it from the file sizes of an
uninterrupted run of the same options, between the last file that must fit and the one that
must fail:
  scene       100 bytes, below scene.toml: the very first file fails
  checkpoint  the size of the checkpoint a --stop-after run left: the next (larger) one fails,
              and the earlier one must stay byte for byte as it was
  history     between the one early checkpoint (--checkpoint-every 20000) and history.csv
  summary     few history rows (--observe-every 1000000), no checkpoints: summary.json is then
              the largest file and fails alone, at the very end
--dry-run is checked too: it succeeds with a 0-byte limit and leaves a complete run untouched even
with --force. Then, where mounting is allowed (root in a mount namespace: `unshare --mount`), a real full file
system: a 128 KiB tmpfs that holds scene.toml and an early checkpoint but not history.csv
(ENOSPC instead of EFBIG). Elsewhere that case is skipped with the reason printed.
"""
import argparse
import hashlib
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import faultlib  # noqa: E402
from faultlib import check  # noqa: E402

TIMEOUT = 120  # s; every run here takes about a second


def limited(limit):
    def preexec():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return preexec


def run(exe, out, options, limit=None, expect=None, wrapper=()):
    cmd = [*wrapper, exe, *faultlib.SMALL_RUN, "--out", str(out), *options]
    # stdout/stderr are pipes: the file-size limit applies to regular files only.
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT,
                       preexec_fn=limited(limit) if limit is not None else None)
    r.text = r.stdout + r.stderr
    if expect is not None and r.returncode != expect:
        print(r.text[-3000:])
        sys.exit(f"FAIL  {' '.join(cmd)} exited with {r.returncode}, expected {expect}")
    return r


def sha(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest() if Path(path).exists() else None


def check_failed_cleanly(case, r, out, ref, *culprits):
    print(f"--- {case}: exit {r.returncode}; {r.text.strip().splitlines()[-1] if r.text.strip() else '(no output)'}")
    check(r.returncode == 1, f"{case}: a run that cannot write its files exits with 1 (got {r.returncode})")
    check(any(c in r.text for c in culprits), f"{case}: the message names {' or '.join(culprits)}")
    problems = faultlib.folder_problems(out, ref)
    check(not problems, f"{case}: no file is empty or cut: {problems}")
    check(not faultlib.temporaries(out), f"{case}: no temporary left: {faultlib.temporaries(out)}")
    check(not (out / "summary.json").exists(), f"{case}: no summary.json (it would mark the run done)")


def check_recovers(case, exe, out, ref, options):
    flags = ["--resume"] if (out / "checkpoint.ckpt").exists() else ["--force"]
    r = run(exe, out, options + flags)
    if not check(r.returncode == 0, f"{case}: restarted without the fault ({flags[0]}) the run finishes "
                                    f"(exit {r.returncode})"):
        print(r.text[-2000:])
        return
    sa, sb = json.loads((ref / "summary.json").read_text()), json.loads((out / "summary.json").read_text())
    check(faultlib.without_timing(sa) == faultlib.without_timing(sb),
          f"{case}: and its summary equals the uninterrupted run's (differing: {faultlib.differing_keys(sa, sb)})")
    check((ref / "history.csv").read_bytes() == (out / "history.csv").read_bytes(),
          f"{case}: and so does history.csv, byte for byte")


def size(path):
    return Path(path).stat().st_size


def case_scene(a):
    options = ["--checkpoint-every", "0"]
    ref, out = a.dir / "scene-ref", a.dir / "scene"
    run(a.exe, ref, options, expect=0)
    limit = 100
    check(size(ref / "scene.toml") > limit, f"scene: scene.toml ({size(ref / 'scene.toml')} bytes) exceeds {limit}")
    r = run(a.exe, out, options, limit=limit)
    check_failed_cleanly("scene", r, out, ref, "scene.toml")
    check(not (out / "history.csv").exists(), "scene: nothing computed and written after the first file failed")
    check_recovers("scene", a.exe, out, ref, options)


def case_checkpoint(a):
    options = ["--checkpoint-every", "2000"]
    ref, out = a.dir / "checkpoint-ref", a.dir / "checkpoint"
    run(a.exe, ref, options, expect=0)
    run(a.exe, out, options + ["--stop-after", "10000"], expect=4)
    before, limit = sha(out / "checkpoint.ckpt"), size(out / "checkpoint.ckpt")
    # The next checkpoint holds more history rows, so it is larger than this limit.
    r = run(a.exe, out, options + ["--resume"], limit=limit)
    check_failed_cleanly("checkpoint", r, out, ref, "checkpoint.ckpt")
    check(sha(out / "checkpoint.ckpt") == before,
          "checkpoint: the earlier complete checkpoint.ckpt is untouched, byte for byte")
    check_recovers("checkpoint", a.exe, out, ref, options)


def case_history(a):
    options = ["--checkpoint-every", "20000"]  # one checkpoint, at step 20000, early in the history
    ref, out = a.dir / "history-ref", a.dir / "history"
    run(a.exe, ref, options, expect=0)
    ckpt, hist = size(ref / "checkpoint.ckpt"), size(ref / "history.csv")
    limit = (ckpt + hist) // 2
    if not check(max(ckpt, size(ref / "summary.json"), size(ref / "scene.toml")) < limit < hist,
                 f"history: every other file is below the limit {limit} and history.csv ({hist}) above"):
        return
    r = run(a.exe, out, options, limit=limit)
    # The rows' journal grows with the history: whichever passes the limit first is named.
    check_failed_cleanly("history", r, out, ref, "history.csv", "rows.journal")
    check((out / "checkpoint.ckpt").exists(), "history: the checkpoint written before the failure is kept")
    check_recovers("history", a.exe, out, ref, options)


def case_summary(a):
    options = ["--checkpoint-every", "0", "--observe-every", "1000000"]  # a 7-row history
    ref, out = a.dir / "summary-ref", a.dir / "summary"
    run(a.exe, ref, options, expect=0)
    others = max(size(ref / "history.csv"), size(ref / "scene.toml"))
    summ = size(ref / "summary.json")
    limit = (others + summ) // 2
    if not check(others < limit < summ, f"summary: every other file is below the limit {limit}, "
                                        f"summary.json ({summ}) above"):
        return
    r = run(a.exe, out, options, limit=limit)
    check_failed_cleanly("summary", r, out, ref, "summary.json")
    check_recovers("summary", a.exe, out, ref, options)


def snapshot(folder):
    return {n: sha(folder / n) for n in sorted(os.listdir(folder))}


def case_dry_run(a):
    """--dry-run writes nothing: it succeeds where no file can be written (a limit of 0 bytes), and
    with --force beside a complete run it leaves that run's every file as it was."""
    options = ["--checkpoint-every", "2000"]
    fresh, done = a.dir / "dry-run-fresh", a.dir / "dry-run-done"
    r = run(a.exe, fresh, options + ["--dry-run"], limit=0)
    check(r.returncode == 0, f"dry run: exits with 0 where nothing can be written (got {r.returncode}: {r.text.strip()[-200:]!r})")
    check(not fresh.exists(), "dry run: the --out folder is not even created")
    run(a.exe, done, options, expect=0)
    before = snapshot(done)
    r = run(a.exe, done, options + ["--dry-run", "--force"], limit=0)
    check(r.returncode == 0, f"dry run --force: exits with 0 (got {r.returncode})")
    check(snapshot(done) == before, "dry run --force: the complete run in --out is untouched, file for file")


def case_tmpfs(a):
    unshare = shutil.which("unshare")
    if os.geteuid() != 0 or not unshare:
        print(f"--- tmpfs: SKIPPED (mounting a tmpfs needs root and unshare; euid {os.geteuid()}, unshare {unshare})")
        return
    options = ["--checkpoint-every", "20000"]
    ref, mnt, out = a.dir / "tmpfs-ref", a.dir / "tmpfs-mount", a.dir / "tmpfs-result"
    run(a.exe, ref, options, expect=0)
    mnt.mkdir()
    # In a private mount namespace the tmpfs disappears with the shell, whatever happens; the
    # folder is copied out first (cp -a keeps any temporary) so that it can be checked here.
    script = ('mount -t tmpfs -o size=128k powdem-disk-full "$1" || exit 97\n'
              'shift; mnt=$1; res=$2; shift 2\n'
              '"$@"; rc=$?\n'
              'cp -a "$mnt/run" "$res" 2>/dev/null\n'
              'exit $rc\n')
    wrapper = [unshare, "--mount", "--propagation", "private", "/bin/sh", "-c", script, "sh", str(mnt), str(mnt),
               str(out)]
    cmd = [*wrapper, a.exe, *faultlib.SMALL_RUN, "--out", str(mnt / "run"), *options]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT)
    r.text = r.stdout + r.stderr
    if r.returncode == 97 or "unshare:" in r.text:
        print(f"--- tmpfs: SKIPPED (no tmpfs could be mounted here: {r.text.strip()[-300:]})")
        return
    check(size(ref / "history.csv") > 128 * 1024 > size(ref / "checkpoint.ckpt") + 2 * 4096,
          "tmpfs: 128 KiB holds scene.toml and the checkpoint but not history.csv")
    check_failed_cleanly("tmpfs", r, out, ref, "history.csv", "rows.journal")
    check((out / "checkpoint.ckpt").exists(), "tmpfs: the checkpoint written before the disk filled is kept")
    check_recovers("tmpfs", a.exe, out, ref, options)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--exe", required=True)
    p.add_argument("--dir", required=True, type=Path)
    p.add_argument("--cases", default="scene,checkpoint,history,summary,dry_run,tmpfs")
    a = p.parse_args()
    shutil.rmtree(a.dir, ignore_errors=True)
    a.dir.mkdir(parents=True)
    cases = {"scene": case_scene, "checkpoint": case_checkpoint, "history": case_history, "summary": case_summary,
             "dry_run": case_dry_run, "tmpfs": case_tmpfs}
    for name in a.cases.split(","):
        cases[name](a)
    return faultlib.finish("disk_full.py")


if __name__ == "__main__":
    sys.exit(main())
