#!/usr/bin/env python3
"""Compares two detection digests (detect_digest) of different machines: every word that is
not a number (scenario, landmark ID, cell, rejection reason) must match, every number must
agree within a relative tolerance (last-bit differences of fused multiply-adds and of libm
between x86-64 and aarch64). Prints what differs; exits 1 on any structural difference or a
number out of tolerance.
Usage: compare_digests.py A B [RELATIVE_TOLERANCE]"""
import re
import sys

SPLIT = re.compile(r"[ :,]")


def number(word):
    try:
        return float(word)
    except ValueError:
        return None


def main():
    a_path, b_path = sys.argv[1:3]
    tolerance = float(sys.argv[3]) if len(sys.argv) > 3 else 1e-8
    a_lines = open(a_path).read().splitlines()
    b_lines = open(b_path).read().splitlines()
    if len(a_lines) != len(b_lines):
        print("digests differ in length: %d and %d lines" % (len(a_lines), len(b_lines)))
        return 1
    inexact, worst, failures = 0, 0.0, 0
    for n, (a, b) in enumerate(zip(a_lines, b_lines), 1):
        if a == b:
            continue
        inexact += 1
        a_words, b_words = SPLIT.split(a), SPLIT.split(b)
        if len(a_words) != len(b_words):
            failures += 1
            print("line %d: different detections:\n  %s\n  %s" % (n, a[:200], b[:200]))
            continue
        for x, y in zip(a_words, b_words):
            if x == y:
                continue
            fx, fy = number(x), number(y)
            if fx is None or fy is None:
                failures += 1
                print("line %d: '%s' against '%s'" % (n, x, y))
                break
            relative = abs(fx - fy) / max(1.0, abs(fx))
            worst = max(worst, relative)
            if relative > tolerance:
                failures += 1
                print("line %d: %s against %s (relative %.3g)" % (n, x, y, relative))
                break
    print("compare_digests: %d lines, %d identical, %d with numbers differing in their last "
          "bits (largest relative difference %.3g, tolerance %.0e), %d failures"
          % (len(a_lines), len(a_lines) - inexact, inexact - failures, worst, tolerance, failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
