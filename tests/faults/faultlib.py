"""What the fault tests (kill_resume.py, disk_full.py) share: the small powdem-compact run they
interrupt, the comparison of two runs' results and the check that an output folder holds no
truncated file. Standard library only.
"""
import json
import os
import struct
from pathlib import Path

# A run that finishes in about half a second (60 particles to D0 = 0.70, the whole protocol:
# gas, compaction, unloading, settling, tension), so that a test can run it a dozen times.
# The constant-rate protocol with its gas phase (the defaults before issue 15): 10x faster than the
# quasi-static default, and these tests are about files, not physics.
SMALL_RUN = ["--particles", "60", "--relative-density", "0.7", "--seed", "3", "--quiet", "--no-plot", "--compaction-control", "constant", "--gas-rate-factor", "10"]

# The keys of summary.json that measure the machine, not the run: they differ between two runs of
# the same scene and are the only ones left out when two summaries are compared.
TIMING_KEYS = ["performance"]        # wall_time, steps, us_per_particle_step, threads, precision
STAGE_TIMING_KEYS = ["wall"]         # in every element of "stages"

# Files of an output folder whose content is checked; anything else except a temporary (below)
# or the lock is unexpected.
RUN_FILES = ["scene.toml", "checkpoint.ckpt", "rows.journal", "history.csv", "summary.json"]
JOURNAL_MAGIC = b"powdem record journal"  # io/record_journal.hpp
LOCK_FILE = ".powdem.lock"

failures = []


def check(condition, what):
    print(("ok    " if condition else "FAIL  ") + what, flush=True)
    if not condition:
        failures.append(what)
    return condition


def finish(name):
    if failures:
        print(f"\n{name}: {len(failures)} check(s) FAILED:")
        for f in failures:
            print("  - " + f)
        return 1
    print(f"\n{name}: every check passed")
    return 0


def is_temporary(name):
    """A writer's temporary: powdem's atomic writer names them .<file>.partial-<random>."""
    return ".partial" in name


def without_timing(summary):
    j = dict(summary)
    for k in TIMING_KEYS:
        j.pop(k, None)
    j["stages"] = [{k: v for k, v in s.items() if k not in STAGE_TIMING_KEYS} for s in j.get("stages", [])]
    return j


def differing_keys(a, b):
    """Top-level keys whose values differ (timing keys excluded), for a readable failure."""
    a, b = without_timing(a), without_timing(b)
    return sorted(k for k in set(a) | set(b) if a.get(k, "<absent>") != b.get(k, "<absent>"))


def fnv1a(data):
    h = 14695981039346656037
    for c in data:
        h = ((h ^ c) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def checkpoint_problem(data):
    """None if data is one whole powdem checkpoint, else what is wrong (include/powdem/io/
    checkpoint.hpp: magic, byte-order mark at 21, length at 25, trailer = length + FNV-1a of
    everything before the checksum)."""
    prelude, trailer = 17 + 4 + 4 + 8, 8 + 8
    if len(data) == 0:
        return "0 bytes"
    if not data.startswith(b"powdem checkpoint"):
        return "does not start with the magic"
    if len(data) < prelude + trailer:
        return f"{len(data)} bytes, shorter than the prelude and trailer"
    order = "<" if struct.unpack_from("<I", data, 21)[0] == 0x01020304 else ">"
    total = struct.unpack_from(order + "Q", data, 25)[0]
    if total != len(data):
        return f"length field {total}, file {len(data)} bytes"
    stored_total, stored_sum = struct.unpack_from(order + "QQ", data, len(data) - trailer)
    if stored_total != total or stored_sum != fnv1a(data[:len(data) - 8]):
        return "trailer length or checksum does not match"
    return None


def scene_keys(text):
    return {line.split("=", 1)[0].strip() for line in text.splitlines() if "=" in line and not line.startswith("#")}


def folder_problems(out, reference):
    """What is wrong in output folder `out`, judged against `reference`, the complete folder of
    the same scene run without interruption: every file present must be whole. A file may be
    absent (not written yet) but never empty or cut: scene.toml has every key the reference's
    has; checkpoint.ckpt is a whole checkpoint; history.csv is the reference's first lines (the
    run is deterministic, so whatever part of the history is written is the reference's); a
    summary.json is complete JSON, and since it is written last, history.csv is then complete.
    rows.journal is the one file appended to: it may end anywhere, even inside a record (a
    resume cuts it to its checkpoint's mark), but it starts with its header's magic and holds
    at least the records of the reference's journal it has (the run is deterministic)."""
    out, reference = Path(out), Path(reference)
    problems = []
    names = sorted(os.listdir(out)) if out.is_dir() else []
    for name in names:
        if name not in RUN_FILES and name != LOCK_FILE and not is_temporary(name) and name not in ("vtk", "dump"):
            problems.append(f"unexpected file {name}")
        if name in RUN_FILES and (out / name).stat().st_size == 0:
            problems.append(f"{name} has 0 bytes")
    if "scene.toml" in names:
        text = (out / "scene.toml").read_text(errors="replace")
        missing = scene_keys((reference / "scene.toml").read_text()) - scene_keys(text)
        if not text.endswith("\n") or missing:
            problems.append(f"scene.toml is cut ({len(text)} bytes; keys missing: {sorted(missing)[:5]})")
    if "rows.journal" in names:
        j = (out / "rows.journal").read_bytes()
        ref_journal = (reference / "rows.journal").read_bytes() if (reference / "rows.journal").exists() else b""
        if not j.startswith(JOURNAL_MAGIC[: len(j)]) or (len(j) > len(JOURNAL_MAGIC) and not ref_journal.startswith(j)):
            problems.append(f"rows.journal is not a prefix of the reference's ({len(j)} bytes)")
    if "checkpoint.ckpt" in names:
        why = checkpoint_problem((out / "checkpoint.ckpt").read_bytes())
        if why:
            problems.append(f"checkpoint.ckpt is not whole: {why}")
    ref_history = (reference / "history.csv").read_bytes()
    if "history.csv" in names:
        h = (out / "history.csv").read_bytes()
        if not (h.endswith(b"\n") and ref_history.startswith(h)):
            problems.append(f"history.csv is cut or differs ({len(h)} bytes; the reference's {len(ref_history)} "
                            f"bytes do not start with it as whole lines)")
    if "summary.json" in names:
        try:
            json.loads((out / "summary.json").read_text())
            if "history.csv" not in names or (out / "history.csv").read_bytes() != ref_history:
                problems.append("summary.json is there but history.csv is not the complete history "
                                "(the summary must be written last)")
        except ValueError as e:
            problems.append(f"summary.json is not complete JSON ({(out / 'summary.json').stat().st_size} bytes: {e})")
    return problems


def temporaries(out):
    out = Path(out)
    return sorted(n for n in os.listdir(out) if is_temporary(n)) if out.is_dir() else []
