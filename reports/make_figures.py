#!/usr/bin/python3
"""Draws the figures of a validation report from its results.json.

Usage: make_figures.py RESULTS.json FIGURE_DIR

Every figure is described completely in results.json (series of x and y values, labels, axis
scales), so this script holds no physics: it only draws. It is run by `ibdem verify` without a
shell, under the interpreter that has matplotlib (/usr/bin/python3 on Debian).
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

STYLES = {
    "points": dict(marker="o", linestyle="none"),
    "line": dict(linestyle="-"),
    "dashed": dict(linestyle="--"),
    "dotted": dict(linestyle=":"),
    "linepoints": dict(marker="o", linestyle="-"),
}


GUIDE_STYLES = ["--", ":", "-."]
GUIDE_COLORS = ["0.45", "black", "0.25"]


def finite(v):
    return isinstance(v, (int, float)) and math.isfinite(v)


class Palette:
    """One colour per series or reference line, in matplotlib's default cycle."""

    def __init__(self):
        self.colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        self.n = 0

    def next(self):
        c = self.colors[self.n % len(self.colors)]
        self.n += 1
        return c


def draw_series(ax, fig_spec, palette):
    last_color = None
    for s in fig_spec.get("series", []):
        pts = [(x, y) for x, y in zip(s.get("x", []), s.get("y", [])) if finite(x) and finite(y)]
        if not pts:
            continue
        style = dict(STYLES.get(s.get("style", "line"), STYLES["line"]))
        if s.get("color"):
            style["color"] = s["color"]  # a run and its measured points in one colour
        elif s.get("same_color") and last_color is not None:
            style["color"] = last_color  # e.g. a reference curve drawn in its run's colour
        else:
            style["color"] = palette.next()
        xs, ys = zip(*pts)
        ax.plot(xs, ys, label=s.get("label", ""), markersize=5, linewidth=1.3, **style)
        last_color = style["color"]


def draw_reference_lines(ax, fig_spec, palette):
    """Horizontal reference values (a line) or published intervals (a band), the source in the legend."""
    for line in fig_spec.get("reference_lines", []):
        color = palette.next()
        if finite(line.get("low")) and finite(line.get("high")):
            ax.axhspan(line["low"], line["high"], color=color, alpha=0.25, label=line.get("label", ""))
        elif finite(line.get("y")):
            linestyle = STYLES.get(line.get("style", "dashed"), STYLES["dashed"]).get("linestyle", "--")
            ax.axhline(line["y"], color=color, linestyle=linestyle, linewidth=1.2, label=line.get("label", ""))


def draw_gci(ax, fig_spec, palette):
    """The Richardson-extrapolated value (dashed) and the GCI band of the target run (error bar)."""
    g = fig_spec.get("gci")
    if not g or not finite(g.get("extrapolated")):
        return
    color = palette.next()
    order = f", observed order {g['order']:.2f}" if finite(g.get("order")) else ""
    ax.axhline(g["extrapolated"], color=color, linestyle="--", linewidth=1.2,
               label=f"Richardson extrapolation {g['extrapolated']:.5g}{order}")
    if finite(g.get("x")) and finite(g.get("target_value")) and finite(g.get("band")):
        pct = f" (±{100 * g['gci']:.2g} %)" if finite(g.get("gci")) else ""
        ax.errorbar([g["x"]], [g["target_value"]], yerr=[g["band"]], fmt="none", ecolor=color, elinewidth=1.5,
                    capsize=5, label=f"GCI band at {g.get('target', '')}{pct}")


def draw_slopes(ax, fig_spec):
    """Guide lines of the given orders through the finest point of the first series."""
    slopes = fig_spec.get("slopes", [])
    first = next((s for s in fig_spec.get("series", []) if s.get("x")), None)
    if not slopes or not first:
        return
    pts = [(x, y) for x, y in zip(first["x"], first["y"]) if finite(x) and finite(y) and x > 0 and y > 0]
    if not pts:
        return
    spacing = fig_spec.get("x_is_spacing", True)
    # The finest run: the smallest spacing, or the largest resolution.
    x0, y0 = min(pts) if spacing else max(pts)
    xs = sorted(fig_spec.get("xticks") or [x for x, _ in pts])
    if len(set(xs)) < 2:
        return  # one resolution: no slope to show
    sign = 1 if spacing else -1
    for k, p in enumerate(slopes):
        ys = [y0 * (x / x0) ** (sign * p) for x in xs]
        # Above the data (a series of exactly this order would hide it), named at its far end.
        color = GUIDE_COLORS[k % len(GUIDE_COLORS)]
        ax.plot(xs, ys, color=color, linestyle=GUIDE_STYLES[k % len(GUIDE_STYLES)], linewidth=1.1, zorder=3,
                label=f"slope {p}")
        end = 0 if (xs[0] != x0) else -1
        ax.annotate(f"slope {p}", (xs[end], ys[end]), textcoords="offset points", xytext=(4 if end else -4, 0),
                    ha="left" if end else "right", va="center", fontsize=7, color=color)


def minor_label(y):
    """2 x 10^k and 5 x 10^k, as matplotlib writes its powers of ten; nothing for the other minor ticks."""
    k = math.floor(math.log10(y) + 1e-9)
    m = round(y / 10 ** k, 6)
    return f"${m:g}\\times10^{{{k}}}$" if m in (2, 5) else ""


def set_ticks(ax, fig_spec):
    """Major x ticks at the runs, labelled with their resolution; no minor ticks or their labels."""
    ticks = fig_spec.get("xticks")
    if ticks:
        ax.set_xticks(ticks)
        ax.set_xticklabels(fig_spec.get("xtick_labels") or [f"{t:g}" for t in ticks])
        ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
        lo, hi = min(ticks), max(ticks)
        if fig_spec.get("xscale") == "log" and lo > 0:
            ax.set_xlim(lo / 1.3, hi * 1.3)
    lo, hi = ax.get_ylim()
    if fig_spec.get("yscale") == "log" and lo > 0:
        # Over two decades the powers of ten suffice; over fewer, 2 and 5 of each decade as well.
        few = hi / lo <= 100
        ax.yaxis.set_minor_formatter(matplotlib.ticker.FuncFormatter(lambda y, _: minor_label(y) if few else ""))


def draw_spans(ax, fig_spec):
    """Shaded x intervals (e.g. the kernel's support next to a circle), one shade per label: the
    first of a label in the legend, lighter for each run after the first."""
    shades = {}
    for sp in fig_spec.get("spans", []):
        x0, x1 = sp.get("from"), sp.get("to")
        if not (finite(x0) and finite(x1)):
            continue
        run = sp.get("run", "")
        k = shades.setdefault(run, len(shades))
        label = sp.get("label", "")
        ax.axvspan(x0, x1, color="0.5", alpha=0.28 / (1 + k), lw=0,
                   label=f"{label} ({run})" if label and run else (label or "_"))


def draw(fig_spec, out_dir):
    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=100)
    palette = Palette()
    draw_spans(ax, fig_spec)
    draw_series(ax, fig_spec, palette)
    if len(fig_spec.get("x_range", [])) == 2:
        ax.set_xlim(*fig_spec["x_range"])
    if len(fig_spec.get("y_range", [])) == 2:
        ax.set_ylim(*fig_spec["y_range"])
    if fig_spec.get("xscale") == "log":
        ax.set_xscale("log")
    if fig_spec.get("yscale") == "log":
        ax.set_yscale("log")
    draw_reference_lines(ax, fig_spec, palette)
    draw_gci(ax, fig_spec, palette)
    draw_slopes(ax, fig_spec)
    set_ticks(ax, fig_spec)
    ax.set_title(fig_spec.get("title", ""), fontsize=10)
    ax.set_xlabel(fig_spec.get("xlabel", ""))
    ax.set_ylabel(fig_spec.get("ylabel", ""))
    ax.grid(True, which="major", alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    keep = [(h, l) for h, l in zip(handles, labels) if l and not l.startswith("_")]
    if keep:
        ax.legend(*zip(*keep), fontsize=7)
    fig.tight_layout()
    path = os.path.join(out_dir, fig_spec["file"])
    tmp = path + ".tmp.png"
    fig.savefig(tmp)
    plt.close(fig)
    os.replace(tmp, path)


def read_vti(path, name):
    """One scalar field of a VTK ImageData file written by ibdem (ASCII): (nx, ny, origin, spacing, rows)."""
    import xml.etree.ElementTree as ET

    root = ET.parse(path).getroot()
    image = root.find("ImageData")
    x0, x1, y0, y1 = [int(v) for v in image.get("WholeExtent").split()[:4]]
    nx, ny = x1 - x0 + 1, y1 - y0 + 1
    origin = [float(v) for v in image.get("Origin").split()[:2]]
    spacing = float(image.get("Spacing").split()[0])
    for arr in root.iter("DataArray"):
        if arr.get("Name") == name:
            values = [float(v) for v in arr.text.split()]
            return nx, ny, origin, spacing, [values[j * nx:(j + 1) * nx] for j in range(ny)]
    raise KeyError(f"{path}: no field {name}")


def draw_fields(fig_spec, out_dir, base_dir):
    """Panels of a field (vorticity by default) at several times, with the disks outlined.

    A panel's file is relative to base_dir, the directory of results.json."""
    panels = [p for p in fig_spec.get("panels", []) if os.path.exists(os.path.join(base_dir, p["vti"]))]
    if not panels:
        return
    field = fig_spec.get("field", "vorticity")
    data = [read_vti(os.path.join(base_dir, p["vti"]), field) for p in panels]
    vmax = fig_spec.get("vmax")
    if vmax is None:
        # Symmetric colour range from the 99th percentile of |w| over all panels, so that the
        # thin vortex sheets at the disks do not wash out the wakes.
        mags = sorted(abs(v) for d in data for row in d[4] for v in row)
        vmax = mags[int(0.99 * (len(mags) - 1))] or 1.0
    nx, ny = data[0][0], data[0][1]
    width = 2.2 * len(panels)
    fig, axes = plt.subplots(1, len(panels), figsize=(max(width, 4.0), min(2.0 * ny / nx + 0.8, 9.0)), dpi=90, squeeze=False)
    for ax, p, (nx, ny, origin, h, rows) in zip(axes[0], panels, data):
        extent = [origin[0] - h / 2, origin[0] + (nx - 0.5) * h, origin[1] - h / 2, origin[1] + (ny - 0.5) * h]
        im = ax.imshow(rows, origin="lower", extent=extent, cmap="RdBu_r", vmin=-vmax, vmax=vmax)
        for x, y, r in p.get("disks", []):
            ax.add_patch(plt.Circle((x, y), r, fill=True, color="black"))
        ax.set_title(f"t = {p['time']:g}", fontsize=8)
        ax.tick_params(labelsize=6)
        ax.set_aspect("equal")
    fig.colorbar(im, ax=axes[0].tolist(), shrink=0.8, label=field)
    fig.suptitle(fig_spec.get("title", ""), fontsize=9)
    path = os.path.join(out_dir, fig_spec["file"])
    tmp = path + ".tmp.png"
    fig.savefig(tmp, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, path)


def main():
    if len(sys.argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    with open(sys.argv[1]) as f:
        results = json.load(f)
    out_dir = sys.argv[2]
    os.makedirs(out_dir, exist_ok=True)
    for bench in results.get("benchmarks", []):
        for spec in bench.get("figures", []):
            if spec.get("kind") == "fields":
                draw_fields(spec, out_dir, os.path.dirname(os.path.abspath(sys.argv[1])))
            else:
                draw(spec, out_dir)
    return 0


if __name__ == "__main__":
    sys.exit(main())
