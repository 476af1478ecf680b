#!/usr/bin/env python3
"""Measure the randomness of the winding fault's growth (Eq. 7) on recorded lives: the prognoser's
`increment_noise_ratio` κ (docs/services/prognostics.md, "Growth noise").

    phm-eval --seed 3 --datasets 6 --out DIR        # the tuning lives (never the scored ones)
    tools/eval/growth_noise.py DIR/records

Eq. 7 grows ln W_f at γ = β e^{α T_w}, with T_w set by each flight's random temperatures and loads (§5.1).
So the increment of ln W_f between two checks Δt hours apart is γ̄ Δt plus a random part. For each life
(the faulty actuator's true W_f up to its end of life, one point per distinct check time), γ̄ is the mean
rate (ln W_f at the end minus at the start, over the time). z = (Δ ln W_f − γ̄ Δt) / √Δt, and
κ = sd(z) / γ̄ in √h: the spread of an increment over Δt is κ·(mean increment)/√Δt. Prints one line per
life and the median over the lives. Reads the phm.eval.life/2 records of phm-eval. Standard library only.
"""
import glob
import json
import math
import os
import statistics
import sys


def life_kappa(record):
    faulty = [i for i, f in enumerate(record["winding_fault"]) if f]
    if not faulty:
        return None
    a = faulty[0]
    cols = record["test_columns"]
    it, iw = cols.index("flight_hours"), cols.index("wf_true_%d" % a)
    t_eol = record["t_eol_h"]
    pts = []
    for row in record["tests"]:
        t, w = row[it], row[iw]
        if t is None or w is None or not w > 0.0 or (t_eol is not None and t > t_eol):
            continue
        if not pts or t > pts[-1][0]:
            pts.append((t, math.log(w)))
    if len(pts) < 10:
        return None
    gamma = (pts[-1][1] - pts[0][1]) / (pts[-1][0] - pts[0][0])
    z = [((y1 - y0) - gamma * (t1 - t0)) / math.sqrt(t1 - t0) for (t0, y0), (t1, y1) in zip(pts, pts[1:])]
    return gamma, statistics.pstdev(z), len(z)


def main(argv):
    if len(argv) != 2:
        sys.exit("usage: growth_noise.py RECORDS_DIR")
    files = sorted(glob.glob(os.path.join(argv[1], "*.json")))
    if not files:
        sys.exit(f"{argv[1]}: no life records (*.json)")
    kappas = []
    for path in files:
        with open(path) as f:
            record = json.load(f)
        r = life_kappa(record)
        if r is None:
            continue
        gamma, sd, n = r
        kappas.append(sd / gamma)
        print(f"{record['dataset']}: mean rate {gamma:.4f} /h, sd(z) {sd:.4f} /sqrt(h), kappa {sd / gamma:.3f} sqrt(h), {n} increments")
    if not kappas:
        sys.exit("no faulty life with enough checks")
    print(f"median kappa over {len(kappas)} lives: {statistics.median(kappas):.3f} sqrt(h)")


if __name__ == "__main__":
    main(sys.argv)
