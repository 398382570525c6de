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

STYLES = {
    "points": dict(marker="o", linestyle="none"),
    "line": dict(linestyle="-"),
    "dashed": dict(linestyle="--"),
    "dotted": dict(linestyle=":"),
    "linepoints": dict(marker="o", linestyle="-"),
}


def draw(fig_spec, out_dir):
    fig, ax = plt.subplots(figsize=(6.0, 4.0), dpi=90)
    last_color = None
    for s in fig_spec.get("series", []):
        xs = [x for x in s.get("x", [])]
        ys = [y for y in s.get("y", [])]
        if not xs:
            continue
        style = dict(STYLES.get(s.get("style", "line"), STYLES["line"]))
        if s.get("same_color") and last_color is not None:
            style["color"] = last_color  # e.g. a reference curve drawn in its run's colour
        lines = ax.plot(xs, ys, label=s.get("label", ""), markersize=4, linewidth=1.2, **style)
        last_color = lines[0].get_color()
    if fig_spec.get("xscale") == "log":
        ax.set_xscale("log")
    if fig_spec.get("yscale") == "log":
        ax.set_yscale("log")
    # Reference slopes through the first point of the first series (convergence plots).
    slopes = fig_spec.get("slopes", [])
    first = next((s for s in fig_spec.get("series", []) if s.get("x")), None)
    if slopes and first:
        x0, y0 = first["x"][0], first["y"][0]
        xs = sorted(first["x"])
        for p in slopes:
            ys = [y0 * (x / x0) ** p for x in xs]
            ax.plot(xs, ys, color="grey", linestyle=":", linewidth=1.0, label=f"slope {p}")
    ax.set_title(fig_spec.get("title", ""), fontsize=10)
    ax.set_xlabel(fig_spec.get("xlabel", ""))
    ax.set_ylabel(fig_spec.get("ylabel", ""))
    ax.grid(True, which="both", alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    if any(labels):
        ax.legend(fontsize=7)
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


def draw_fields(fig_spec, out_dir):
    """Panels of a field (vorticity by default) at several times, with the disks outlined."""
    panels = [p for p in fig_spec.get("panels", []) if os.path.exists(p["vti"])]
    if not panels:
        return
    field = fig_spec.get("field", "vorticity")
    data = [read_vti(p["vti"], field) for p in panels]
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
                draw_fields(spec, out_dir)
            else:
                draw(spec, out_dir)
    return 0


if __name__ == "__main__":
    sys.exit(main())
