#!/usr/bin/env python3
"""Error against cost of each knob of the paper scene (benchmarks/report_speed_error.cpp):
RMS magnetic force error against wall seconds per simulated millisecond, one curve per knob,
the reference and default settings marked, LAMMPS's fixed-dipole points (run_peers.sh's CSV) on
the same axes.

    plot_speed_error.py perf_speed_error.csv [lammps_points.csv] [out.png]
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def main():
    data = rows(sys.argv[1])
    peers = rows(sys.argv[2]) if len(sys.argv) > 2 and sys.argv[2] != "-" else []
    out = sys.argv[3] if len(sys.argv) > 3 else "docs/figures/perf_speed_error.png"
    floor = 1e-7  # exact zeros (the reference itself) drawn at the floor
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    ref = [r for r in data if r["knob"] == "reference"]
    default = [r for r in data if r["knob"] == "default"]
    markers = {"tolerance": "o", "periodic": "s", "interval": "^", "near": "v", "moments": "P", "table_update": "X",
               "extrapolate": "h", "restart": "d", "moment_reach": "*", "far_field": "p", "far_forces": "X", "far_motion": "8",
               "dt": "D"}
    for knob, marker in markers.items():
        pts = [r for r in data if r["knob"] == knob]
        if not pts:
            continue  # a sweep of other knobs only
        if knob == "interval":
            pts = ref + default + pts
        if knob in ("tolerance", "dt"):
            pts = pts + default
        if not pts:
            continue
        pts.sort(key=lambda r: float(r["s_per_simulated_ms"]))
        x = [float(r["s_per_simulated_ms"]) for r in pts]
        y = [max(float(r["rms_force_error"]), floor) for r in pts]
        scattered = knob in ("periodic", "extrapolate", "restart", "moment_reach", "far_field", "far_forces",
                             "far_motion")  # several knobs: points, named
        ax.plot(x, y, marker=marker, label=knob, linestyle="none" if scattered else "-")
        for r, xi, yi in zip(pts, x, y):
            if knob == "periodic":
                ax.annotate(r["setting"].replace(" ", "\n", 1), (xi, yi), fontsize=6, xytext=(3, 3), textcoords="offset points")
            elif scattered:
                name = r["setting"].replace(" near-field update", "").replace(" extrapolated", "").replace(" slab table=32", "")
                name = name.replace("from the solve's moments", "restarted").replace("sweeps within", "sw. in")
                name = name.replace(" 20um 2 sweeps far field every ", " L=").replace(" steps", "")
                name = name.replace(" 20um 2 sweeps far field and motion every ", " L=") + (
                    " motion" if knob == "far_motion" else "")
                ax.annotate(name, (xi, yi), fontsize=6, xytext=(3, 3),
                            textcoords="offset points")
    for r in default:
        ax.plot(float(r["s_per_simulated_ms"]), max(float(r["rms_force_error"]), floor), "k*", markersize=14,
                label="default (K=10)", zorder=5)
    for r in peers:
        ax.plot(float(r["s_per_simulated_ms"]), float(r["rms_force_error"]), "rx", markersize=9, mew=2)
        ax.annotate("LAMMPS " + r["peer"], (float(r["s_per_simulated_ms"]), float(r["rms_force_error"])), fontsize=6,
                    color="r", xytext=(3, -8), textcoords="offset points")
    ax.axhline(1e-3, color="grey", linestyle=":", linewidth=1)
    ax.axvline(1.0, color="grey", linestyle=":", linewidth=1)
    ax.text(1.0, 1.2e-3, " target 1: 1e-3 at 1 s per ms (wall, 2 cores)", fontsize=7, color="grey")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("CPU seconds per simulated millisecond (one thread)")
    ax.set_ylabel("RMS magnetic force error vs converged solve")
    window = data[0]["window_ms"] if data else "?"
    ax.set_title(f"Paper scene (0.3 T, 362 spheres): error against cost, {window} ms windows")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    print("wrote", out)


if __name__ == "__main__":
    main()
