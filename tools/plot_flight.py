#!/usr/bin/python3
"""Flight report from one or several quadtrack flight CSVs, overlaid.

Reads the CSVs `quadtrack-sim run --out` writes, the daemon's flight logs and
`quadtrack-replay --out` (the same columns plus the daemon's link and timing
columns) and draws, for every flight at once:

  tracking  the error d (eq. 10) over time, the mission's segments shaded;
            x, y and z against the reference w and the TPC-shifted target
            x_des (eq. 15); the x-y path against the reference path
  controls  u_f, u_s, u_z, u_psi with their bounds; the solver's time per
            tick and its residual ||F||
  daemon    (flights with the daemon's columns) pose age, pose-to-command
            latency and tick jitter histograms; the supervisor's state

and prints (and draws) a table of d's RMS and maximum per mission segment.
PNG by default (one tall image), a PDF of one page per part with --pdf.

usage: plot_flight.py FLIGHT.csv [MORE.csv ...] [-o OUT] [--pdf] [--title TEXT]
                      [--label NAME ...] [--time t|mission_t|flight_s]
"""
import argparse
import csv
import math
import os
import sys

import numpy as np

# matplotlib is imported only to render (pyplot()): a CSV refused before that costs no import.
plt = None

# What every flight CSV has (control/flight_record.hpp); the rest is optional.
REQUIRED = ("t", "mission_t", "mode", "segment", "w_x", "w_y", "w_z", "x", "y", "z", "d",
            "u_f", "u_s", "u_z", "u_psi")
TEXT = {"mode", "result", "nmpc_status", "estimate_status", "state"}
DAEMON = ("state", "pose_age_ms", "latency_us", "jitter_us")
STATES = ["init", "landed", "taking_off", "flying", "failsafe", "landing", "emergency"]
CONTROLS = ("u_f", "u_s", "u_z", "u_psi")


class BadCsv(Exception):
    pass


def load(path):
    """{column: numpy array (numbers) or list (text)} of one flight CSV."""
    try:
        with open(path, newline="") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if not header or header == [""]:
                raise BadCsv(f"{path}: empty (no header line)")
            missing = [c for c in REQUIRED if c not in header]
            if missing:
                raise BadCsv(f"{path}: not a flight CSV: missing columns {', '.join(missing)}")
            rows = [r for r in reader if r]
    except OSError as error:
        raise BadCsv(f"{path}: {error.strerror}") from error
    except (UnicodeDecodeError, csv.Error) as error:
        raise BadCsv(f"{path}: not a CSV ({error})") from error
    if not rows:
        raise BadCsv(f"{path}: no rows after the header")
    columns = {}
    for index, name in enumerate(header):
        cells = []
        for line, row in enumerate(rows, start=2):
            if len(row) != len(header):
                raise BadCsv(f"{path}: line {line} has {len(row)} fields, the header {len(header)}")
            cells.append(row[index])
        if name in TEXT:
            columns[name] = cells
            continue
        try:
            columns[name] = np.array([float(c) if c != "" else math.nan for c in cells])
        except ValueError:
            bad = next(c for c in cells if not _is_number(c))
            raise BadCsv(f"{path}: column '{name}' is not numeric: '{bad}'") from None
    return columns


def _is_number(text):
    try:
        float(text)
        return True
    except ValueError:
        return text == ""


def from_mission(flight):
    """The rows from the first one flown on the mission (all if none is)."""
    first = next((i for i, m in enumerate(flight["mode"]) if m == "mission"), 0)
    return {k: v[first:] for k, v in flight.items()}


def has(flight, *names):
    return all(n in flight for n in names)


def finite(values):
    values = np.asarray(values, dtype=float)
    return values[np.isfinite(values)]


def mission_segments(flight):
    """[(segment, first index, last index)] of the contiguous runs flown on the mission."""
    runs = []
    for i, (mode, seg) in enumerate(zip(flight["mode"], flight["segment"])):
        if mode != "mission":
            continue
        seg = int(seg)
        if runs and runs[-1][0] == seg and runs[-1][2] == i - 1:
            runs[-1][2] = i
        else:
            runs.append([seg, i, i])
    return [tuple(r) for r in runs]


def segment_table(flights, time):
    """Rows: (flight, segment label, rows, from s, to s, RMS d, max d)."""
    table = []
    for name, f in flights:
        t = f[time]
        runs = mission_segments(f)
        groups = [(str(seg), np.arange(a, b + 1)) for seg, a, b in runs]
        if runs:
            groups.append(("mission", np.concatenate([g for _, g in groups])))
        else:
            groups.append(("all (no mission rows)", np.arange(len(t))))
        for label, idx in groups:
            d = finite(f["d"][idx])
            if d.size == 0:
                continue
            table.append((name, label, int(idx.size), float(t[idx[0]]), float(t[idx[-1]]),
                          float(np.sqrt(np.mean(d * d))), float(np.max(d))))
    return table


def print_table(table, out):
    header = ("flight", "segment", "rows", "from_s", "to_s", "rms_d_m", "max_d_m")
    width = max([len(header[0])] + [len(r[0]) for r in table])
    out.write(f"{header[0]:<{width}}  {header[1]:<10} {header[2]:>6} {header[3]:>8} "
              f"{header[4]:>8} {header[5]:>8} {header[6]:>8}\n")
    for r in table:
        out.write(f"{r[0]:<{width}}  {r[1]:<10} {r[2]:>6} {r[3]:>8.2f} {r[4]:>8.2f} "
                  f"{r[5]:>8.4f} {r[6]:>8.4f}\n")


# --- panels: each draws one axes for every flight -----------------------------

def colors():
    return pyplot().rcParams["axes.prop_cycle"].by_key()["color"]


def panel_d(ax, flights, time):
    ref = flights[0][1]
    shade = ("#f2f2f2", "#e4ecf7")
    for k, (seg, a, b) in enumerate(mission_segments(ref)):
        ax.axvspan(ref[time][a], ref[time][b], color=shade[k % 2], zorder=0)
        ax.text(0.5 * (ref[time][a] + ref[time][b]), 1.0, f"seg {seg}", fontsize=6,
                ha="center", va="top", transform=ax.get_xaxis_transform(), color="grey")
    for i, (name, f) in enumerate(flights):
        ax.plot(f[time], f["d"], color=colors()[i % len(colors())], linewidth=1, label=name)
    ax.set(xlabel=f"{time} [s]", ylabel="d [m]",
           title="tracking error d = |w - x| (eq. 10), mission segments shaded")


def panel_axis(axis):
    def draw(ax, flights, time):
        ref = flights[0][1]
        ax.plot(ref[time], ref[f"w_{axis}"], color="k", linewidth=1, label=f"reference w_{axis}")
        for i, (name, f) in enumerate(flights):
            c = colors()[i % len(colors())]
            ax.plot(f[time], f[axis], color=c, linewidth=1, label=f"{axis} ({name})")
            if f"x_des_{axis}" in f:
                ax.plot(f[time], f[f"x_des_{axis}"], color=c, linewidth=0.8, linestyle="--",
                        label=f"target x_des ({name})")
        ax.set(xlabel=f"{time} [s]", ylabel=f"{axis} [m]",
               title=f"{axis} against the reference and the TPC-shifted target")
    return draw


def panel_path(ax, flights, time):
    ref = flights[0][1]
    on_mission = np.array([m == "mission" for m in ref["mode"]])
    if not on_mission.any():
        on_mission[:] = True
    ax.plot(ref["w_x"][on_mission], ref["w_y"][on_mission], color="k", linewidth=1,
            label="reference w (mission)")
    for i, (name, f) in enumerate(flights):
        c = colors()[i % len(colors())]
        ax.plot(f["x"], f["y"], color=c, linewidth=1, label=name)
        ax.plot(f["x"][0], f["y"][0], "o", color=c, markersize=3)
    ax.set(xlabel="x [m]", ylabel="y [m]", title="path in the x-y plane")
    ax.set_aspect("equal", adjustable="datalim")


def panel_control(column):
    def draw(ax, flights, time):
        for i, (name, f) in enumerate(flights):
            ax.plot(f[time], f[column], color=colors()[i % len(colors())], linewidth=0.8,
                    label=name)
        for bound in (-1.0, 1.0):
            ax.axhline(bound, color="red", linewidth=0.8, linestyle=":")
        ax.set_ylim(-1.15, 1.15)
        ax.set(xlabel=f"{time} [s]", ylabel=f"{column} [-]", title=f"{column}, bounds +-1")
    return draw


def panel_column(column, ylabel, title, log=False):
    def draw(ax, flights, time):
        drawn = 0
        for i, (name, f) in enumerate(flights):
            if column not in f or finite(f[column]).size == 0:
                continue
            values = np.asarray(f[column], dtype=float)
            if log:
                values = np.where(values > 0, values, np.nan)
            ax.plot(f[time], values, color=colors()[i % len(colors())], linewidth=0.8, label=name)
            drawn += 1
        if log and drawn:
            ax.set_yscale("log")
        if not drawn:
            ax.text(0.5, 0.5, "not in these CSVs\n(a replay leaves solver time out)",
                    ha="center", va="center", transform=ax.transAxes, color="grey")
        ax.set(xlabel=f"{time} [s]", ylabel=ylabel, title=title)
    return draw


def panel_histogram(column, xlabel, title):
    def draw(ax, flights, time):
        daemon = [(n, f) for n, f in flights if column in f and finite(f[column]).size]
        if not daemon:
            ax.text(0.5, 0.5, "no values", ha="center", va="center", transform=ax.transAxes)
        else:
            # The bulk, not the outliers (they are counted in the end bins).
            high = max(np.percentile(finite(f[column]), 99.5) for _, f in daemon)
            low = min(np.percentile(finite(f[column]), 0.5) for _, f in daemon)
            bins = np.linspace(low, high if high > low else low + 1, 50)
            for i, (name, f) in enumerate(flights):
                if column not in f or finite(f[column]).size == 0:
                    continue
                v = finite(f[column])
                ax.hist(np.clip(v, bins[0], bins[-1]), bins=bins, histtype="step",
                        color=colors()[i % len(colors())],
                        label=f"{name}: p50 {np.median(v):.0f}, p99 {np.percentile(v, 99):.0f}")
            ax.set_yscale("log")
        ax.set(xlabel=xlabel, ylabel="ticks", title=title)
    return draw


def panel_state(ax, flights, time):
    for i, (name, f) in enumerate(flights):
        if "state" not in f:
            continue
        y = [STATES.index(s) if s in STATES else -1 for s in f["state"]]
        ax.step(f[time], y, where="post", color=colors()[i % len(colors())], linewidth=1,
                label=name)
    ax.set_yticks(range(len(STATES)))
    ax.set_yticklabels(STATES, fontsize=7)
    ax.set_ylim(-0.5, len(STATES) - 0.5)
    ax.set(xlabel=f"{time} [s]", title="supervisor state (logged ticks: airborne)")


def panel_table(ax, table):
    ax.axis("off")
    cells = [[r[0], r[1], str(r[2]), f"{r[3]:.2f}", f"{r[4]:.2f}", f"{r[5]:.4f}", f"{r[6]:.4f}"]
             for r in table]
    if not cells:
        return
    t = ax.table(cellText=cells, colLabels=["flight", "segment", "rows", "from s", "to s",
                                            "RMS d [m]", "max d [m]"], loc="upper center")
    t.auto_set_font_size(False)
    t.set_fontsize(7)
    t.scale(1, 1.2)
    ax.set_title("d per mission segment")


def pages(flights, table):
    """[(page title, rows)]; a row is [(panel, column span)], three columns wide."""
    out = [
        ("tracking", [[(panel_d, 2), (panel_path, 1)],
                      [(panel_axis("x"), 1), (panel_axis("y"), 1), (panel_axis("z"), 1)]]),
        ("controls and solver", [
            [(panel_control("u_f"), 1), (panel_control("u_s"), 1), (panel_control("u_z"), 1)],
            [(panel_control("u_psi"), 1),
             (panel_column("solve_us", "solve time [us]", "solver time per tick"), 1),
             (panel_column("residual", "||F||", "continuation residual", log=True), 1)]]),
    ]
    if any(has(f, *DAEMON) for _, f in flights):
        out.append(("daemon", [
            [(panel_histogram("pose_age_ms", "pose age [ms]", "pose age at the tick"), 1),
             (panel_histogram("latency_us", "latency [us]", "pose received -> command sent"), 1),
             (panel_histogram("jitter_us", "jitter [us]", "tick jitter |interval - period|"),
              1)],
            [(panel_state, 3)]]))
    rows_needed = max(1, math.ceil((len(table) + 1) / 12))
    out.append(("segments", [[(lambda ax, fl, tm: panel_table(ax, table), 3)]] * 1
                + [[]] * (rows_needed - 1)))
    return out


def draw_rows(fig, grid, first_row, rows, flights, time):
    for r, row in enumerate(rows):
        col = 0
        for panel, span in row:
            ax = fig.add_subplot(grid[first_row + r, col:col + span])
            panel(ax, flights, time)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=6, loc="best")
            if ax.axison:
                ax.grid(True, alpha=0.3)
            col += span


def pyplot():
    """matplotlib.pyplot on the Agg backend, imported on first use."""
    global plt
    if plt is None:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot
        plt = matplotlib.pyplot
    return plt


def render(flights, table, out, pdf, title, time):
    pyplot()
    book = pages(flights, table)
    if pdf:
        from matplotlib.backends.backend_pdf import PdfPages
        with PdfPages(out) as doc:
            for name, rows in book:
                fig = plt.figure(figsize=(16, 4.2 * len(rows)))
                grid = fig.add_gridspec(len(rows), 3)
                draw_rows(fig, grid, 0, rows, flights, time)
                fig.suptitle(f"{title} - {name}" if title else name)
                fig.tight_layout(rect=(0, 0, 1, 0.97))
                doc.savefig(fig)
                plt.close(fig)
        return
    all_rows = [row for _, rows in book for row in rows]
    fig = plt.figure(figsize=(16, 3.6 * len(all_rows)))
    grid = fig.add_gridspec(len(all_rows), 3)
    draw_rows(fig, grid, 0, all_rows, flights, time)
    if title:
        fig.suptitle(title)
    fig.tight_layout(rect=(0, 0, 1, 0.99 if title else 1))
    fig.savefig(out, dpi=90)
    plt.close(fig)


def labels_for(paths, given):
    if given:
        if len(given) != len(paths):
            raise BadCsv(f"--label given {len(given)} times for {len(paths)} CSVs")
        return given
    names = [os.path.splitext(os.path.basename(p))[0] for p in paths]
    seen = {}
    out = []
    for n in names:
        seen[n] = seen.get(n, 0) + 1
        out.append(n if seen[n] == 1 else f"{n} ({seen[n]})")
    return out


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("csv", nargs="+", help="flight CSVs (sim, daemon, replay)")
    parser.add_argument("-o", "--out", help="file to write (default: FIRST-report.png or .pdf)")
    parser.add_argument("--pdf", action="store_true", help="a PDF, one page per part")
    parser.add_argument("--title", default="", help="figure title")
    parser.add_argument("--label", action="append", default=[], help="a name per CSV, in order")
    parser.add_argument("--time", default="t", choices=("t", "mission_t", "flight_s"),
                        help="time axis: controller time t (default), mission time, or the "
                             "daemon's time since take-off")
    args = parser.parse_args(argv)
    try:
        names = labels_for(args.csv, args.label)
        flights = [(name, load(path)) for name, path in zip(names, args.csv)]
        if args.time not in flights[0][1]:
            raise BadCsv(f"{args.csv[0]}: no column '{args.time}' for --time")
        for path, (_, f) in zip(args.csv, flights):
            if args.time not in f:
                raise BadCsv(f"{path}: no column '{args.time}' for --time")
    except BadCsv as error:
        print(f"plot_flight: {error}", file=sys.stderr)
        return 1
    if args.time == "mission_t":
        # Before its mission starts a flight has no mission time: from its first mission tick on.
        flights = [(name, from_mission(f)) for name, f in flights]
    out = args.out or os.path.splitext(args.csv[0])[0] + ("-report.pdf" if args.pdf else
                                                          "-report.png")
    table = segment_table(flights, args.time)
    print_table(table, sys.stdout)
    try:
        render(flights, table, out, args.pdf, args.title, args.time)
    except OSError as error:
        print(f"plot_flight: {out}: {error.strerror}", file=sys.stderr)
        return 1
    print(f"plot_flight: wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
