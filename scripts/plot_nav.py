#!/usr/bin/python3
"""Plots of `starfix nav` / `starfix e2e` outputs: nav_rmse.png (RMSE and mean 3-sigma of position, velocity and
attitude vs time, every row) and nav_trial0_<row>.png (the first trial's per-axis errors with their 3-sigma bounds,
like the paper's Figures 6-11). Run with Debian's /usr/bin/python3 (python3-matplotlib). Usage: plot_nav.py OUTDIR"""
import csv
import glob
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) for r in rows] for k in rows[0]} if rows else {}


def main(out):
    series = sorted(glob.glob(os.path.join(out, "timeseries_*.csv")))
    if not series:
        print("plot_nav.py: no timeseries_*.csv in", out)
        return 1
    fig, axes = plt.subplots(3, 1, figsize=(9, 10), sharex=True)
    quantities = [("pos", "position error (m)"), ("vel", "velocity error (m/s)"), ("att", "attitude error (arcsec)")]
    units = {"pos": "m", "vel": "mps", "att": "arcsec"}
    for path in series:
        name = os.path.basename(path)[len("timeseries_"):-4]
        d = read(path)
        for ax, (q, label) in zip(axes, quantities):
            line, = ax.semilogy(d["t_s"], d[f"{q}_rmse_{units[q]}"], label=f"{name} RMSE")
            ax.semilogy(d["t_s"], d[f"{q}_3sigma_{units[q]}"], "--", color=line.get_color(), lw=0.8)
            ax.set_ylabel(label)
    axes[0].legend(fontsize=7, ncol=2)
    axes[0].set_title("RMSE over trials (solid) and mean filter 3-sigma (dashed)")
    axes[-1].set_xlabel("time since lift-off (s)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "nav_rmse.png"), dpi=110)
    plt.close(fig)

    for path in sorted(glob.glob(os.path.join(out, "trial0_*.csv"))):
        name = os.path.basename(path)[len("trial0_"):-4]
        d = read(path)
        fig, axes = plt.subplots(3, 3, figsize=(12, 8), sharex=True)
        for row, (q, label) in enumerate([("dr", "m"), ("dv", "m/s"), ("th", "arcsec")]):
            for col, a in enumerate("xyz"):
                ax = axes[row][col]
                s = [3 * v for v in d[f"sigma_{q}{a}"]]
                ax.plot(d["t_s"], d[f"{q}{a}"], lw=0.8)
                ax.plot(d["t_s"], s, "r--", lw=0.6)
                ax.plot(d["t_s"], [-v for v in s], "r--", lw=0.6)
                ax.set_title(f"{q}_{a} ({label})", fontsize=9)
        for ax in axes[-1]:
            ax.set_xlabel("t (s)")
        fig.suptitle(f"{name}: first trial, error and +-3 sigma")
        fig.tight_layout()
        fig.savefig(os.path.join(out, f"nav_trial0_{name}.png"), dpi=100)
        plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
