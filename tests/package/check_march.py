#!/usr/bin/python3
"""The README's -march advice, checked on this machine (test powdem.package.march).

    check_march.py <baseline exe> <-march=native -ffp-contract=off exe> <-march=native exe>

The three are the package consumer (tests/package/main.cpp) built from one source for baseline
x86-64, for this machine's instruction set with FMA contraction off, and with the compiler's default
contraction. The README says the first two give the same trajectory to the bit; this fails if their
compaction fingerprints differ. The third is reported, not judged: whether the compiler fuses a
multiply-add somewhere that matters depends on the compiler and the CPU.
"""
import re
import subprocess
import sys


def fingerprint(exe):
    out = subprocess.run([exe], capture_output=True, text=True, check=False)
    if out.returncode != 0:
        sys.exit(f"check_march: {exe} exited {out.returncode}:\n{out.stdout}{out.stderr}")
    m = re.search(r"^compaction fingerprint: ([0-9a-f]{16})$", out.stdout, re.M)
    if not m:
        sys.exit(f"check_march: {exe} printed no 'compaction fingerprint' line:\n{out.stdout}")
    return m.group(1)


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    baseline, strict, native = (fingerprint(exe) for exe in sys.argv[1:])
    print(f"baseline x86-64:                   {baseline}")
    print(f"-march=native -ffp-contract=off:   {strict}")
    print(f"-march=native (default contraction): {native}"
          + ("  (same bits here)" if native == baseline else "  (differs: the compiler fused multiply-adds)"))
    if strict != baseline:
        sys.exit("check_march: -march=native -ffp-contract=off changed the trajectory against the baseline "
                 "build; the README promises the same bits")
    print("check_march: OK")


if __name__ == "__main__":
    main()
