#!/usr/bin/env python3
"""Tabulate the prognoser's health map (feature -> fault ratio W_f) from a phm-feature-analysis grid.

    phm-feature-analysis --levels 15 --wf-max 0.7 --seeds 20 --seed 2 --csv grid.csv
    tools/eval/health_map.py grid.csv fv > map.json

For every W_f level > 0 of the grid: the geometric mean of the feature over the level's tests (the
prognoser works on logs, so the geometric mean is the level's centre in that scale). Prints
{"feature": [...], "fault_ratio": [...]} for the "health_map" key of phm-prognostics' "prognoser" block
(docs/services/prognostics.md). Fails when the means are not strictly increasing: such a feature has no
monotone map and cannot be used this way. Standard library only.
"""
import collections
import csv
import json
import math
import sys


def main(argv):
    if len(argv) != 3:
        sys.exit("usage: health_map.py GRID_CSV FEATURE")
    path, name = argv[1], argv[2]
    levels = collections.defaultdict(list)
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if name not in row:
                sys.exit(f"{path}: no column '{name}'")
            w = float(row["wf"])
            x = float(row[name])
            if w > 0.0:
                if not (x > 0.0 and math.isfinite(x)):
                    sys.exit(f"{path}: {name} = {x} at W_f {w}: a health map needs positive values")
                levels[w].append(math.log(x))
    ws = sorted(levels)
    fs = [math.exp(sum(levels[w]) / len(levels[w])) for w in ws]
    if len(ws) < 2 or any(b <= a for a, b in zip(fs, fs[1:])):
        sys.exit(f"{name}: the level means are not strictly increasing in W_f: no monotone health map")
    json.dump({"feature": fs, "fault_ratio": ws}, sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main(sys.argv)
