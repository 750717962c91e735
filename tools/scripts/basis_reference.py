#!/usr/bin/env python3
"""Independent numpy reference for `wavefit basis --matrix=P|Q|G`.

Builds the refinement matrix P^j, the Gram matrix G^j and the minimal-support semiorthogonal
wavelet matrix Q^j of the endpoint-interpolating B-splines of degree m (Ude, Atkeson & Riley 2000,
section 3.1; Stollnitz, DeRose & Salesin) by a different route from the C++ library:

  * B-splines by the triangular Cox-de Boor table (NURBS Book A2.2), vectorised over points;
  * G by Gauss-Legendre with m + 2 points per knot interval (the library uses m - r + 1);
  * P by L2 projection, P = G^{j+1}^-1 <phi^{j+1}, phi^j>, instead of knot insertion;
  * Q column i (left half) the SVD null vector of (P^T G^{j+1}) on the window of fine
    coefficients [max(i, 2i - m), e), e the smallest end with fewer touched coarse functions than
    coefficients (touch decided from the knot supports, not from the numbers); unit L2 norm; first
    nonzero positive; the right half the mirror image.

With --wavefit=BIN it runs BIN basis for every degree and level asked and compares: P and G
entrywise, Q column by column up to sign, all to --tolerance relative to the largest entry of
that matrix.
Exit status 0 when everything agrees, 1 otherwise. Prints one line per (degree, matrix) and the
largest errors.
"""

import argparse
import subprocess
import sys
import time

import numpy as np


def knots(m, j):
    n = 2 ** j
    return np.concatenate([np.zeros(m), np.arange(n + 1) / n, np.ones(m)])


def basis_funs(m, j, t):
    """Nonzero B-splines at the points t: (first index per point, values of shape (len(t), m+1))."""
    u = knots(m, j)
    n = 2 ** j
    t = np.asarray(t, dtype=float)
    span = m + np.minimum(np.floor(t * n).astype(int), n - 1)
    values = np.zeros((t.size, m + 1))
    values[:, 0] = 1.0
    left = np.zeros((t.size, m + 1))
    right = np.zeros((t.size, m + 1))
    for p in range(1, m + 1):
        left[:, p] = t - u[span + 1 - p]
        right[:, p] = u[span + p] - t
        saved = np.zeros(t.size)
        for r in range(p):
            temp = values[:, r] / (right[:, r + 1] + left[:, p - r])
            values[:, r] = saved + right[:, r + 1] * temp
            saved = left[:, p - r] * temp
        values[:, p] = saved
    return span - m, values


def gauss_points(j, count):
    x, w = np.polynomial.legendre.leggauss(count)
    h = 1.0 / 2 ** j
    starts = np.arange(2 ** j) * h
    t = (starts[:, None] + 0.5 * h * (x[None, :] + 1.0)).ravel()
    weights = np.tile(0.5 * h * w, 2 ** j)
    return t, weights


def gram(m, j):
    n = 2 ** j + m
    t, w = gauss_points(j, m + 2)
    first, values = basis_funs(m, j, t)
    g = np.zeros((n, n))
    for a in range(m + 1):
        for b in range(m + 1):
            np.add.at(g, (first + a, first + b), w * values[:, a] * values[:, b])
    return g


def refinement(m, j):
    """P^j by L2 projection of the coarse B-splines onto V^{j+1}."""
    n0, n1 = 2 ** j + m, 2 ** (j + 1) + m
    t, w = gauss_points(j + 1, m + 2)  # Coarse and fine B-splines are polynomials here.
    fine_first, fine = basis_funs(m, j + 1, t)
    coarse_first, coarse = basis_funs(m, j, t)
    mixed = np.zeros((n1, n0))
    for a in range(m + 1):
        for b in range(m + 1):
            np.add.at(mixed, (fine_first + a, coarse_first + b), w * fine[:, a] * coarse[:, b])
    return np.linalg.solve(gram(m, j + 1), mixed)


def wavelets(m, j, p=None, g1=None):
    n0, n1, nw = 2 ** j + m, 2 ** (j + 1) + m, 2 ** j
    if p is None:
        p = refinement(m, j)
    if g1 is None:
        g1 = gram(m, j + 1)
    a = p.T @ g1
    u0, u1 = knots(m, j), knots(m, j + 1)
    # touches[i, k]: coarse B-spline i and fine B-spline k overlap on an interval.
    lo = np.maximum(u0[:n0, None], u1[None, :n1])
    hi = np.minimum(u0[m + 1:m + 1 + n0, None], u1[None, m + 1:m + 1 + n1])
    touches = hi > lo
    q = np.zeros((n1, nw))
    for i in range((nw + 1) // 2):
        s = max(i, 2 * i - m)
        e = s + 1
        while True:
            rows = np.flatnonzero(touches[:, s:e].any(axis=1))
            if rows.size < e - s:
                break
            e += 1
            if e > n1:
                raise RuntimeError(f"no window for m={m} j={j} i={i}")
        block = a[np.ix_(rows, np.arange(s, e))]
        v = np.linalg.svd(block)[2][-1]
        v /= np.sqrt(v @ g1[s:e, s:e] @ v)
        nz = np.flatnonzero(np.abs(v) > 1e-12 * np.abs(v).max())
        if v[nz[0]] < 0:
            v = -v
        q[s:e, i] = v
        if nw - 1 - i != i:
            q[:, nw - 1 - i] = q[::-1, i]
    return q


def run_wavefit(binary, m, j, matrix):
    out = subprocess.run([binary, "basis", f"--degree={m}", f"--level={j}", f"--matrix={matrix}"],
                         check=True, capture_output=True, text=True).stdout
    lines = out.strip().split("\n")
    rows = len(lines)
    values = np.array(out.replace("\n", ",").rstrip(",").split(","), dtype=float)
    return values.reshape(rows, -1)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--wavefit", required=True, help="path to the wavefit program")
    parser.add_argument("--degrees", default="1,2,3,4,5")
    parser.add_argument("--min-level", type=int, default=0)
    parser.add_argument("--max-level", type=int, default=10)
    parser.add_argument("--tolerance", type=float, default=1e-9)
    args = parser.parse_args()
    start = time.time()
    failures = []
    for m in [int(d) for d in args.degrees.split(",")]:
        worst = {"P": 0.0, "Q": 0.0, "G": 0.0}
        for j in range(args.min_level, args.max_level + 1):
            p = refinement(m, j)
            g1 = gram(m, j + 1)
            reference = {"P": p, "Q": wavelets(m, j, p, g1), "G": gram(m, j)}
            for name, expected in reference.items():
                got = run_wavefit(args.wavefit, m, j, name)
                if got.shape != expected.shape:
                    failures.append(f"m={m} j={j} {name}: shape {got.shape} != {expected.shape}")
                    continue
                if name == "Q":
                    # Columns up to sign.
                    signs = np.sign(np.sum(got * expected, axis=0))
                    signs[signs == 0] = 1.0
                    got = got * signs[None, :]
                error = np.abs(got - expected).max() / np.abs(expected).max()
                worst[name] = max(worst[name], error)
                if not error <= args.tolerance:
                    failures.append(f"m={m} j={j} {name}: relative error {error:.3g}")
        print(f"degree {m}, levels {args.min_level}..{args.max_level}: max relative error "
              f"P {worst['P']:.3g}, Q {worst['Q']:.3g}, G {worst['G']:.3g}")
    print(f"{time.time() - start:.1f} s")
    for failure in failures:
        print("FAIL", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
