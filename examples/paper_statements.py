#!/usr/bin/env python3
"""The paper's statements (Tsujimoto et al. 2025, §3), measured on sweep folders.

    python3 examples/paper_statements.py out/sweep_chain out/sweep_shear

Each sweep folder holds J<J>_seed<seed>/timeseries.csv (examples/sweep_paper.sh). Prints, per
statement, the metric of docs/paper_reproduction.md as mean +- spread (half the min-max range)
over the seeds, and whether the claimed difference exceeds the seed spread. Standard library only.
"""
import csv
import glob
import math
import os
import re
import sys

MU0 = 1.25663706212e-6
ZETA3 = 1.2020569031595942


def runs(folder):
    """{J: [series, ...]} for the J<J>_seed<s> sub-folders of a sweep folder."""
    out = {}
    for path in sorted(glob.glob(os.path.join(folder, "J*_seed*", "timeseries.csv"))):
        m = re.search(r"J([0-9.]+)_seed(\d+)", path)
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        if rows:
            out.setdefault(float(m.group(1)), []).append(
                {k: [float(r[k]) for r in rows] for k in rows[0]})
    return out


def stat(values):
    values = [v for v in values if not math.isnan(v)]
    if not values:
        return float("nan"), float("nan")
    return sum(values) / len(values), (max(values) - min(values)) / 2


def fmt(pair, digits=3):
    mean, spread = pair
    return f"{mean:.{digits}g} +- {spread:.2g}"


def late(series, key, fraction=0.25):
    v = series[key]
    n = max(1, int(len(v) * fraction))
    return v[-n:]


def mean(v):
    v = [x for x in v if not math.isnan(x)]
    return sum(v) / len(v) if v else float("nan")


def std(v):
    m = mean(v)
    return math.sqrt(mean([(x - m) ** 2 for x in v])) if v else float("nan")


def until(series, t_end):
    """The series cut at time t_end [s] (compare a longer still run on a shear run's window)."""
    n = sum(1 for t in series["time_s"] if t <= t_end * (1 + 1e-9))
    return {k: v[:n] for k, v in series.items()}


def half_time(series):
    """First time the mean cluster size reaches half its late-time mean [s]."""
    target = 0.5 * mean(late(series, "mean_cluster_size"))
    for t, s in zip(series["time_s"], series["mean_cluster_size"]):
        if s >= target:
            return t
    return float("nan")


def early_speed(series, window_s=2e-4):
    return mean([v for t, v in zip(series["time_s"], series["mean_speed_m_s"]) if 0 < t <= window_s])


def holds(a, b):
    """True when mean a exceeds mean b by more than both spreads."""
    return a[0] - b[0] > a[1] + b[1]


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    still = runs(sys.argv[1])
    shear = runs(sys.argv[2]) if len(sys.argv) > 2 else {}
    Js = sorted(still)
    print("## Still fluid (chain formation)\n")
    print("| J [T] | seeds | t_end [ms] | clusters at t_end | z_alignment at t_end | spanning at t_end | "
          "t_half [ms] | mean speed, first 0.2 ms [m/s] | late cluster count | late relative change |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    summary = {}
    for J in Js:
        rs = still[J]
        end = lambda key: stat([r[key][-1] for r in rs])
        th = stat([1e3 * half_time(r) for r in rs])
        sp = stat([early_speed(r) for r in rs])
        lc = stat([mean(late(r, "n_clusters")) for r in rs])
        change = stat([(max(late(r, "n_clusters")) - min(late(r, "n_clusters"))) / max(1.0, mean(late(r, "n_clusters")))
                       for r in rs])
        summary[J] = dict(th=th, sp=sp, lc=lc)
        print(f"| {J:g} | {len(rs)} | {1e3 * rs[0]['time_s'][-1]:.2g} | {fmt(end('n_clusters'))} | "
              f"{fmt(end('z_alignment'))} | {fmt(end('spanning_clusters'))} | {fmt(th)} | {fmt(sp)} | "
              f"{fmt(lc)} | {fmt(change)} |")
    if len(Js) >= 2:
        lo, hi = Js[0], Js[-1]
        print(f"\nStatement 2 (faster at higher J): t_half {lo:g} T vs {hi:g} T: "
              f"{'holds' if holds(summary[lo]['th'], summary[hi]['th']) else 'not shown'}; "
              f"early mean speed: {'holds' if holds(summary[hi]['sp'], summary[lo]['sp']) else 'not shown'}.")
        spread = max(summary[J]['lc'][1] for J in Js)
        values = [summary[J]['lc'][0] for J in Js]
        print(f"Statement 3 (late cluster count independent of J): late counts {', '.join(f'{v:.3g}' for v in values)}; "
              f"range {max(values) - min(values):.3g} against the largest seed spread {spread:.3g}.")
    if shear:
        print("\n## Shear flow\n")
        print("| J [T] | seeds | late tilt [deg] | late std of cluster count (shear) | same, still | "
              "late stress_xz [Pa] | late upper-wall stress [Pa] | late lower-wall stress [Pa] | "
              "walls' virial prediction [Pa] |")
        print("|---|---|---|---|---|---|---|---|---|")
        for J in sorted(shear):
            rs = shear[J]
            tilt = stat([mean(late(r, "tilt_deg")) for r in rs])
            fl = stat([std(late(r, "n_clusters")) for r in rs])
            # the still runs on the same window as the shear runs (they may run longer)
            fl_still = (stat([std(late(until(r, rs[0]["time_s"][-1]), "n_clusters")) for r in still[J]])
                        if J in still else (float("nan"),) * 2)
            sxz = stat([mean(late(r, "stress_xz_Pa")) for r in rs])
            up = stat([mean(late(r, "wall_shear_stress_Pa")) for r in rs])
            low = stat([mean(late(r, "lower_wall_shear_stress_Pa")) for r in rs])
            # Virial theorem, steady state: particle part of stress_xz = (1/2 - a/H)(tau_lower - tau_upper)
            # (wall contacts at centre height a = 5 um, H = 0.1 mm), plus the fluid's mu gamma_dot = 10 Pa.
            pred = stat([0.45 * (mean(late(r, "lower_wall_shear_stress_Pa")) - mean(late(r, "wall_shear_stress_Pa"))) + 10.0
                         for r in rs])
            print(f"| {J:g} | {len(rs)} | {fmt(tilt)} | {fmt(fl)} | {fmt(fl_still)} | {fmt(sxz)} | {fmt(up)} | {fmt(low)} | {fmt(pred)} |")
        print("\nSingle-chain estimate (PHYSICS.md, point dipoles, affine tilt), phi = 0.19, beta = 0.999, "
              "at the centre field H0 of the magnets:")
        for J, H0 in ((0.1, 3.11e4), (0.3, 9.34e4), (0.5, 1.56e5)):
            scale = 0.19 * MU0 * 0.999 ** 2 * H0 ** 2
            print(f"- J = {J} T: phi mu0 beta^2 H0^2 = {scale:.3g} Pa; peak of sigma_xz, the (5cos^2-1) form, "
                  f"1.236 x = {1.236 * scale:.3g} Pa ({1.236 * 0.725 ** 2 * scale:.3g} Pa at the demagnetized "
                  f"field 0.725 H0); the (5cos^2-3) zx form peaks at 0.5208 x = {0.5208 * scale:.3g} Pa")
    return 0


if __name__ == "__main__":
    sys.exit(main())
