#!/usr/bin/python3
"""Fits the polynomial of powdem's arc cosine (include/powdem/contact/detail/arc_cosine.hpp).

acos is reduced to asin(t) on t in [0, 1/2] (docs/theory.md section 3, "The crown's arc cosine"),
and asin(t) = t + t z P(z) with z = t^2 in [0, 1/4], where

    P(z) = (asin(sqrt z) - sqrt z) / z^(3/2),   P(0) = 1/6.

P is interpolated at the Chebyshev nodes of [0, 1/4] in 50-digit arithmetic (mpmath), which is
within a small factor of the best uniform approximation, and written in powers of z for Horner's
rule. The degree is the lowest at which the fit's own error, z |P - fit| <= |P - fit| / 4 relative
to asin(t), stays below 2^-60 (double) or 2^-30 (float): far below the half ulp of rounding the
result. The rounded coefficients are then checked the way the header evaluates them (IEEE double
or float operations, no fused multiply-add) against mpmath's acos on a dense grid of [-1, 1].

Prints the coefficients and the largest error in ulps. Usage: fit_arc_cosine.py [--check N]
"""
import argparse
import struct

import mpmath
import numpy

mpmath.mp.dps = 50


def target(z):
    if z == 0:
        return mpmath.mpf(1) / 6
    t = mpmath.sqrt(z)
    return (mpmath.asin(t) - t) / (z * t)


def fit(degree):
    n = degree + 1
    nodes = [mpmath.mpf(1) / 8 + mpmath.mpf(1) / 8 * mpmath.cos(mpmath.pi * (j + mpmath.mpf(1) / 2) / n) for j in range(n)]
    vandermonde = mpmath.matrix([[z ** k for k in range(n)] for z in nodes])
    values = mpmath.matrix([target(z) for z in nodes])
    coefficients = mpmath.lu_solve(vandermonde, values)
    return [coefficients[k] for k in range(n)]


def fit_error(coefficients):
    worst = mpmath.mpf(0)
    for j in range(2001):
        z = mpmath.mpf(j) / 8000
        p = mpmath.mpf(0)
        for c in reversed(coefficients):
            p = p * z + c
        worst = max(worst, abs(p - target(z)))
    return worst


def lowest_degree(limit):
    for degree in range(2, 30):
        coefficients = fit(degree)
        if fit_error(coefficients) / 4 < limit:
            return coefficients
    raise RuntimeError("no degree below 30 reaches the limit")


def to_float32(x):
    return struct.unpack("f", struct.pack("f", x))[0]


def evaluate(s, coefficients, rounding):
    """The header's arithmetic, operation by operation, rounded after each as IEEE does."""
    r = rounding
    half_pi_hi = r(float(mpmath.pi / 2))
    half_pi_lo = r(float(mpmath.pi / 2 - half_pi_hi))
    pi_hi = r(float(mpmath.pi))
    pi_lo = r(float(mpmath.pi - pi_hi))
    a = abs(s)
    near_one = a > 0.5
    z = r(r(1.0 - a) * 0.5) if near_one else r(a * a)
    if not near_one:
        t = a
    elif rounding is to_float32:
        t = float(numpy.sqrt(numpy.float32(z)))  # correctly rounded, as the SIMD square root
    else:
        t = float(numpy.sqrt(numpy.float64(z)))
    p = coefficients[-1]
    for c in reversed(coefficients[:-1]):
        p = r(r(p * z) + c)
    asin_t = r(t + r(r(t * z) * p))
    acos_a = r(2.0 * asin_t) if near_one else r(half_pi_hi - r(asin_t - half_pi_lo))
    return r(pi_hi - r(acos_a - pi_lo)) if s < 0 else acos_a


def ulps(value, exact, rounding):
    if rounding is to_float32:
        spacing = float(numpy.spacing(numpy.float32(abs(float(exact)))))
    else:
        spacing = float(numpy.spacing(abs(float(exact))))
    return float(abs(mpmath.mpf(value) - exact)) / spacing


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", type=int, default=200001, help="grid points on [-1, 1] for the ulp check")
    args = parser.parse_args()
    for name, limit, rounding, digits in (("double", mpmath.mpf(2) ** -60, float, 17), ("float", mpmath.mpf(2) ** -30, to_float32, 9)):
        coefficients = [rounding(float(c)) for c in lowest_degree(limit)]
        worst, where = 0.0, None
        rng = numpy.random.default_rng(1)
        grid = numpy.concatenate([numpy.linspace(-1.0, 1.0, args.check), rng.uniform(-1.0, 1.0, args.check)])
        for s in grid:
            s = rounding(float(s))
            e = ulps(evaluate(s, coefficients, rounding), mpmath.acos(mpmath.mpf(s)), rounding)
            if e > worst:
                worst, where = e, s
        print(f"{name}: degree {len(coefficients) - 1}, largest error {worst:.3f} ulp at s = {where!r}")
        for c in coefficients:
            print(f"    {c:.{digits}g}")


if __name__ == "__main__":
    main()
