#!/usr/bin/python3
"""Every citation of the theory in the code resolves: each "Eq. N" cited under include/,
examples/, tests/, benchmarks/ and docs/ is stated in docs/theory.md (a line ending in "(Eq. N)"),
and each "theory.md section N" (or "sections N-M", "section N.M", "section 3 (i)") names a
section that exists there. model.md, the paper's notes that theory.md replaces, is checked the
same way while citations of it remain.

    check_citations.py <source dir>

Exits 1 and lists every citation that does not resolve, with its file and line."""

import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
theory = (root / "docs" / "theory.md").read_text(encoding="utf-8")

# What theory.md states.
equations = {int(n) for n in re.findall(r"\(Eq\. (\d+)\)\s*$", theory, re.MULTILINE)}
sections = set(re.findall(r"^##+ (\d+(?:\.\d+)?)\.? ", theory, re.MULTILINE))
# The loose points of section 3 are bold list items "**(i)" and "**(ii)".
loose_points = {f"3 ({m})" for m in re.findall(r"\*\*\((i+)\)", theory)}

SCANNED = ("include", "examples", "tests", "benchmarks", "docs", "README.md")
SUFFIXES = {".hpp", ".cpp", ".h", ".py", ".md", ".txt", ".cmake"}
eq_re = re.compile(r"\bEqs?\.\s?(\d+(?:\s?[-,]\s?\d+)*)")
sec_re = re.compile(r"\b(?:theory|model)\.md,?\s+(?:sections?\s+)?(\d+(?:\.\d+)?(?:\s?[-,]\s?\d+(?:\.\d+)?)*)(\s\((?:i+)\))?")


def numbers(text):
    """'9-13, 20' -> [9, ..., 13, 20]."""
    out = []
    for part in re.split(r"\s?,\s?", text):
        if "-" in part:
            lo, hi = (int(float(x)) for x in part.split("-"))
            out.extend(range(lo, hi + 1))
        else:
            out.append(part)
    return out


def files():
    for name in SCANNED:
        path = root / name
        if path.is_file():
            yield path
        elif path.is_dir():
            for f in sorted(path.rglob("*")):
                if f.is_file() and f.suffix in SUFFIXES and "validation/" not in f.as_posix()[len(str(root)):]:
                    yield f


problems = []
checked_eq = checked_sec = 0
for f in files():
    rel = f.relative_to(root)
    for lineno, line in enumerate(f.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
        for m in eq_re.finditer(line):
            for n in numbers(m.group(1)):
                checked_eq += 1
                if int(n) not in equations:
                    problems.append(f"{rel}:{lineno}: Eq. {n} is not stated in docs/theory.md")
        for m in sec_re.finditer(line):
            for s in numbers(m.group(1)):
                checked_sec += 1
                if str(s) not in sections:
                    problems.append(f"{rel}:{lineno}: section {s} does not exist in docs/theory.md")
            if m.group(2):
                point = "3" + m.group(2)
                if point not in loose_points:
                    problems.append(f"{rel}:{lineno}: section {point.strip()} does not exist in docs/theory.md")

if problems:
    print("\n".join(problems))
    print(f"{len(problems)} citation(s) of the theory do not resolve")
    sys.exit(1)
if checked_eq == 0 or checked_sec == 0:
    print(f"no citations found under {root} (equations: {checked_eq}, sections: {checked_sec}): wrong directory?")
    sys.exit(1)
print(f"{checked_eq} equation and {checked_sec} section citations resolve in docs/theory.md "
      f"(Eq. {min(equations)}-{max(equations)}, sections {', '.join(sorted(sections, key=float))})")
