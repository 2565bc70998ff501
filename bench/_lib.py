"""What every bench script shares: the tree's folders and programs, the one percentile rule, and
the JSON writer. Imported by the scripts beside it (a script's own folder is on sys.path).

The percentile is the nearest rank, as common/core/include/coplan/percentile.hpp computes it
in C++: the smallest value with at least p % of the sample at or below it (the median of 24
values is the 12th). Every published median and percentile uses it."""
import json, math, os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "build", "bin")
SCENARIOS = os.path.join(ROOT, "deploy", "scenarios")
NETNS = os.path.join(ROOT, "tests", "dds", "netns_run.sh")


def pct(xs, p):
    """Nearest-rank percentile p in [0, 100] of xs; None for an empty sample."""
    xs = sorted(xs)
    if not xs:
        return None
    rank = math.ceil(p / 100.0 * len(xs))
    return xs[min(max(rank, 1), len(xs)) - 1]


def write_json(doc, out):
    """Writes doc to the file out, or to stdout for "-"."""
    text = json.dumps(doc, indent=1)
    if out == "-":
        print(text)
    else:
        with open(out, "w") as f:
            f.write(text + "\n")
