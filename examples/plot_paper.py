#!/usr/bin/env python3
"""Figures in the style of Tsujimoto et al. 2025 from mrfluid's paper-scene output folders.

    python3 examples/plot_paper.py OUT_DIR [OUT_DIR ...] [--figures DIR]

Each OUT_DIR is the --output folder of paper_chain_formation or paper_shear_flow (timeseries.csv,
manifest.json, snapshots/frame_*.xyz). Writes PNGs into --figures (default: the first OUT_DIR):
  snapshots_<run>.png      particles seen from -y and from +z, coloured by cluster (Figs. 3, 7)
  clusters.png             number of clusters (Figs. 4, 8)
  cluster_size.png         particles per cluster (Figs. 5, 9)
  mean_speed.png           mean speed (Fig. 6)
  stress.png               stress_xz and the wall shear stresses
Runs with the same scene and polarization but different seeds are drawn as their mean with the
min-max spread shaded. Needs matplotlib: Debian's /usr/bin/python3 with python3-matplotlib
(apt-get install python3-matplotlib); this script re-runs itself there if the current
interpreter lacks it.
"""
import csv
import json
import os
import sys


def ensure_matplotlib():
    try:
        import matplotlib  # noqa: F401
        return
    except ImportError:
        pass
    debian = "/usr/bin/python3"
    if os.path.realpath(sys.executable) != os.path.realpath(debian) and os.path.exists(debian) \
            and os.environ.get("MRFLUID_PLOT_REEXEC") != "1":
        os.environ["MRFLUID_PLOT_REEXEC"] = "1"
        os.execv(debian, [debian] + sys.argv)
    sys.exit("plot_paper.py: matplotlib is missing: apt-get install python3-matplotlib "
             "(then run with /usr/bin/python3)")


def read_series(folder):
    with open(os.path.join(folder, "timeseries.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]} if rows else {}


def read_manifest(folder):
    try:
        with open(os.path.join(folder, "manifest.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def read_xyz(path):
    """Extended XYZ frame: returns (lattice lengths, list of (x, y, z, radius, cluster))."""
    with open(path) as f:
        n = int(f.readline())
        header = f.readline()
        lattice = [float(v) for v in header.split('Lattice="')[1].split('"')[0].split()]
        fields = header.split("Properties=")[1].split()[0].split(":")
        names, cols, col = [], {}, 0
        for k in range(0, len(fields), 3):
            cols[fields[k]] = col
            col += int(fields[k + 2])
        particles = []
        for _ in range(n):
            v = f.readline().split()
            p = cols["pos"]
            particles.append((float(v[p]), float(v[p + 1]), float(v[p + 2]),
                              float(v[cols["radius"]]), int(v[cols["cluster"]])))
    return (lattice[0], lattice[4], lattice[8]), particles


def label_of(manifest, folder):
    p = manifest.get("parameters", {})
    if "polarization_T" in p:
        return f'{p.get("scene", "")} J = {p["polarization_T"]:g} T'
    return os.path.basename(os.path.normpath(folder))


def plot_snapshots(plt, folder, figures, tag):
    frames = sorted(f for f in os.listdir(os.path.join(folder, "snapshots")) if f.endswith(".xyz"))
    if not frames:
        return
    picks = [frames[0], frames[len(frames) // 2], frames[-1]]
    fig, axes = plt.subplots(2, len(picks), figsize=(4 * len(picks), 8))
    for col, name in enumerate(picks):
        (lx, ly, lz), ps = read_xyz(os.path.join(folder, "snapshots", name))
        colours = [plt.cm.tab20(c % 20) if c >= 0 else (0.75, 0.75, 0.75, 1.0) for *_, c in ps]
        for row, (i, j, xlabel, ylabel, w, h) in enumerate(
                [(0, 2, "x [um]", "z [um]", lx, lz), (0, 1, "x [um]", "y [um]", lx, ly)]):
            ax = axes[row][col]
            for p, c in zip(ps, colours):
                ax.add_patch(plt.Circle((1e6 * p[i], 1e6 * p[j]), 1e6 * p[3], color=c, alpha=0.8))
            ax.set_xlim(0, 1e6 * w)
            ax.set_ylim(0, 1e6 * h)
            ax.set_aspect("equal")
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ylabel)
        with open(os.path.join(folder, "snapshots", name)) as f:
            f.readline()
            header = f.readline()
        time = header.split("Time=")[1].split()[0] if "Time=" in header else "?"
        axes[0][col].set_title(f"t = {1e3 * float(time):.2f} ms (seen from -y)")
        axes[1][col].set_title("seen from +z")
    fig.tight_layout()
    fig.savefig(os.path.join(figures, f"snapshots_{tag}.png"), dpi=110)
    plt.close(fig)


def main():
    args = sys.argv[1:]
    if not args or args[0] in ("-h", "--help"):
        print(__doc__)
        return 0
    figures = None
    if "--figures" in args:
        k = args.index("--figures")
        figures = args[k + 1]
        del args[k:k + 2]
    folders = args
    figures = figures or folders[0]
    os.makedirs(figures, exist_ok=True)
    ensure_matplotlib()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = {}
    for folder in folders:
        groups.setdefault(label_of(read_manifest(folder), folder), []).append(read_series(folder))
    panels = [("n_clusters", "number of clusters", "clusters.png"),
              ("mean_cluster_size", "particles per cluster", "cluster_size.png"),
              ("mean_speed_m_s", "mean speed [m/s]", "mean_speed.png"),
              ("stress_xz_Pa", "stress_xz [Pa]", "stress.png")]
    for key, ylabel, filename in panels:
        fig, ax = plt.subplots(figsize=(6, 4))
        for label, runs in sorted(groups.items()):
            runs = [r for r in runs if key in r and r[key]]
            if not runs:
                continue
            n = min(len(r["time_s"]) for r in runs)
            t = [1e3 * v for v in runs[0]["time_s"][:n]]
            values = [[r[key][k] for r in runs] for k in range(n)]
            mean = [sum(v) / len(v) for v in values]
            line, = ax.plot(t, mean, label=f"{label} ({len(runs)} run{'s' if len(runs) > 1 else ''})")
            if len(runs) > 1:
                ax.fill_between(t, [min(v) for v in values], [max(v) for v in values],
                                color=line.get_color(), alpha=0.2)
            if key == "stress_xz_Pa":
                wall = [sum(r["wall_shear_stress_Pa"][k] for r in runs) / len(runs) for k in range(n)]
                ax.plot(t, [-w for w in wall], "--", color=line.get_color(), label=f"{label}: -upper wall")
        ax.set_xlabel("time [ms]")
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(figures, filename), dpi=110)
        plt.close(fig)
    for folder in folders:
        tag = os.path.basename(os.path.normpath(folder))
        if os.path.isdir(os.path.join(folder, "snapshots")):
            plot_snapshots(plt, folder, figures, tag)
    print(f"plot_paper.py: figures in {figures}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
