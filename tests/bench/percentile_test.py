#!/usr/bin/env python3
"""bench/_lib.py's pct is the nearest rank, as percentile.hpp (tests/core/percentile_test.cpp
asserts the same cases in C++)."""
import os, sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench"))
from _lib import pct  # noqa: E402

v = list(range(24, 0, -1))
cases = [(pct(v, 50), 12), (pct(v, 90), 22), (pct(v, 99), 24), (pct(v, 100), 24), (pct(v, 0), 1),
         (pct([7.5], 90), 7.5), (pct([], 50), None)]
bad = [(got, want) for got, want in cases if got != want]
if bad:
    print("pct differs from the nearest rank:", bad)
    sys.exit(1)
print("pct: nearest rank, as percentile.hpp")
