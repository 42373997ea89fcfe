#!/usr/bin/python3
"""Plots quadtrack flight CSVs like the paper's Figs. 2, 7 and 8.

Panels: the tracking error d (eq. 10) over time; x and y over time against
the reference w; the x-y path against the reference path; the controls.
Several CSVs (e.g. a flight without and with TPC) are overlaid.

usage: plot_flight.py FLIGHT.csv [MORE.csv ...] -o OUT.png [--title TEXT]
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

NEEDED = ("t", "w_x", "w_y", "x", "y", "d", "u_f", "u_s", "u_z", "u_psi")


def load(path):
    """Returns {column: [float or str]} of one flight CSV."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [c for c in NEEDED if c not in (reader.fieldnames or [])]
        if missing:
            raise ValueError(f"{path}: missing columns {', '.join(missing)}")
        columns = {name: [] for name in reader.fieldnames}
        for row in reader:
            for name, value in row.items():
                try:
                    columns[name].append(float(value))
                except ValueError:
                    columns[name].append(value)
    if not columns["t"]:
        raise ValueError(f"{path}: no rows")
    return columns


def label_of(path):
    return os.path.splitext(os.path.basename(path))[0]


def plot(flights, out, title):
    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5))
    ax_d, ax_xy, ax_path, ax_u = axes[0][0], axes[0][1], axes[1][0], axes[1][1]
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]

    for i, (name, f) in enumerate(flights):
        c = colors[i % len(colors)]
        ax_d.plot(f["t"], f["d"], color=c, label=name)
        ax_xy.plot(f["t"], f["x"], color=c, label=f"x ({name})")
        ax_xy.plot(f["t"], f["y"], color=c, linestyle="--", label=f"y ({name})")
        ax_path.plot(f["x"], f["y"], color=c, label=name)
        ax_path.plot(f["x"][0], f["y"][0], "o", color=c, markersize=4)
        for col, style in (("u_f", "-"), ("u_s", "--"), ("u_z", ":"), ("u_psi", "-.")):
            ax_u.plot(f["t"], f[col], color=c, linestyle=style, linewidth=1,
                      label=f"{col} ({name})")

    # The reference once (it is the same mission for every overlaid flight).
    ref = flights[0][1]
    ax_xy.plot(ref["t"], ref["w_x"], color="k", linewidth=1, label="x_des = w_x")
    ax_xy.plot(ref["t"], ref["w_y"], color="k", linewidth=1, linestyle="--", label="y_des = w_y")
    ax_path.plot(ref["w_x"], ref["w_y"], color="k", linewidth=1, label="reference w")

    ax_d.set(xlabel="t [s]", ylabel="d [m]", title="tracking error d = |w - x| (eq. 10)")
    ax_xy.set(xlabel="t [s]", ylabel="position [m]", title="x, y against the reference")
    ax_path.set(xlabel="x [m]", ylabel="y [m]", title="path in the x-y plane")
    ax_path.set_aspect("equal", adjustable="datalim")
    ax_u.set(xlabel="t [s]", ylabel="u [-]", title="controls (bounds +-1)")
    ax_u.axhline(1.0, color="grey", linewidth=0.5)
    ax_u.axhline(-1.0, color="grey", linewidth=0.5)
    for ax in (ax_d, ax_xy, ax_path, ax_u):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("csv", nargs="+", help="flight CSV from quadtrack-sim run --out")
    parser.add_argument("-o", "--out", required=True, help="PNG to write")
    parser.add_argument("--title", default="", help="figure title")
    args = parser.parse_args(argv)
    try:
        flights = [(label_of(p), load(p)) for p in args.csv]
    except (OSError, ValueError) as error:
        print(f"plot_flight: {error}", file=sys.stderr)
        return 1
    plot(flights, args.out, args.title)
    print(f"plot_flight: wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
