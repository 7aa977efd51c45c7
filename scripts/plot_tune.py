#!/usr/bin/python3
"""Plots of `starfix centroid-tune` results: tune.png (error over the CRLB and error vs SNR), scurve.png, and
gradient.png (bias and error over the CRLB against the background's slope) when the gradient was swept.
Run with Debian's /usr/bin/python3 (python3-matplotlib). Usage: plot_tune.py OUTDIR"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main(out):
    rows = read(os.path.join(out, "tune.csv"))
    algorithms = sorted({r["algorithm"] for r in rows})
    # One curve per algorithm and combination of the non-SNR parameters, coloured by that combination.
    def other(r):
        return (float(r["psf_sigma_px"]), float(r["background_e"]), float(r["read_noise_e"]), int(r["window_px"]),
                float(r["threshold_sigma"]), float(r["gradient_e_px"]))
    combos = sorted({other(r) for r in rows})
    colours = plt.cm.viridis([i / max(1, len(combos) - 1) for i in range(len(combos))])
    fig, axes = plt.subplots(2, len(algorithms), figsize=(4.2 * len(algorithms), 7.5), squeeze=False, sharex=True)
    varying = [i for i in range(6) if len({c[i] for c in combos}) > 1]
    names = ["σ", "bg", "rn", "w", "thr", "grad"]
    for col, alg in enumerate(algorithms):
        top, bottom = axes[0][col], axes[1][col]
        for ci, combo in enumerate(combos):
            rs = sorted((r for r in rows if r["algorithm"] == alg and other(r) == combo), key=lambda r: float(r["snr"]))
            if not rs:
                continue
            snr = [float(r["snr"]) for r in rs]
            label = " ".join(f"{names[i]}={combo[i]:g}" for i in varying) or alg
            top.plot(snr, [float(r["ratio"]) for r in rs], marker="o", color=colours[ci], label=label)
            bottom.plot(snr, [float(r["rms_error_px"]) for r in rs], marker="o", color=colours[ci])
            bottom.plot(snr, [float(r["crlb_px"]) for r in rs], "--", color=colours[ci], lw=1)
            for r, x in zip(rs, snr):
                if float(r["saturated_fraction"]) > 0.01:
                    top.annotate("sat", (x, float(r["ratio"])), fontsize=7, color="red")
        top.axhline(1.0, color="k", lw=1)
        top.set_yscale("log")
        top.set_title(f"{alg}: RMS error / CRLB")
        bottom.set_xscale("log")
        bottom.set_yscale("log")
        bottom.set_xlabel("SNR")
        bottom.set_title(f"{alg}: RMS error per axis [px] (dashed: CRLB)")
        for ax in (top, bottom):
            ax.grid(True, which="both", alpha=0.3)
        top.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "tune.png.tmp.png"), dpi=90)
    os.replace(os.path.join(out, "tune.png.tmp.png"), os.path.join(out, "tune.png"))

    if len({float(r["gradient_e_px"]) for r in rows}) > 1:
        plot_gradient(rows, algorithms, out)

    srows = read(os.path.join(out, "scurve.csv"))
    saturated = {(r["algorithm"], r["psf_sigma_px"], r["snr"]) for r in rows if float(r["saturated_fraction"]) > 0.01}
    curves = {}
    for r in srows:
        key = (r["algorithm"], r["psf_sigma_px"], r["snr"])
        if key not in saturated:
            curves.setdefault(key, []).append(r)
    # Per algorithm and PSF width, the highest unsaturated SNR: the S-curve is clearest there.
    best = {}
    for (alg, sig, snr), rs in curves.items():
        if (alg, sig) not in best or float(snr) > float(best[(alg, sig)][0]):
            best[(alg, sig)] = (snr, rs)
    sigmas = sorted({float(sig) for (_, sig) in best})
    colours = {s_: plt.cm.viridis(i / max(1, len(sigmas) - 1)) for i, s_ in enumerate(sigmas)}
    fig, axes = plt.subplots(1, len(algorithms), figsize=(4.2 * len(algorithms), 3.8), squeeze=False, sharey=True)
    for col, alg in enumerate(algorithms):
        ax = axes[0][col]
        for (a, sig), (snr, rs) in sorted(best.items()):
            if a != alg:
                continue
            ax.plot([float(r["phase_px"]) for r in rs], [float(r["bias_px"]) for r in rs], marker=".",
                    color=colours[float(sig)], label=f"σ={float(sig):g} SNR {float(snr):.0f}")
        ax.axhline(0.0, color="k", lw=1)
        ax.set_xlabel("sub-pixel phase of the true x [px]")
        ax.set_title(f"{alg}: S-curve")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    axes[0][0].set_ylabel("mean x error [px]")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "scurve.png.tmp.png"), dpi=90)
    os.replace(os.path.join(out, "scurve.png.tmp.png"), os.path.join(out, "scurve.png"))


def plot_gradient(rows, algorithms, out):
    # Per algorithm: the mean error along the slope and the RMS error, both over the CRLB, against the gradient.
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8), squeeze=False)
    for alg in algorithms:
        rs = sorted((r for r in rows if r["algorithm"] == alg), key=lambda r: float(r["gradient_e_px"]))
        g = [float(r["gradient_e_px"]) for r in rs]
        axes[0][0].plot(g, [float(r["bias_y_px"]) / float(r["crlb_px"]) for r in rs], marker="o", label=alg)
        axes[0][1].plot(g, [float(r["ratio"]) for r in rs], marker="o", label=alg)
    axes[0][0].set_title("mean error along the slope / CRLB")
    axes[0][1].set_title("RMS error / CRLB")
    for ax in axes[0]:
        ax.axhline(0.0 if ax is axes[0][0] else 1.0, color="k", lw=1)
        ax.set_xlabel("background gradient [e-/px per px]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "gradient.png.tmp.png"), dpi=90)
    os.replace(os.path.join(out, "gradient.png.tmp.png"), os.path.join(out, "gradient.png"))


if __name__ == "__main__":
    main(sys.argv[1])
