#!/usr/bin/env python3
"""The convergence study of the 5-D capture region (bench/vv_convergence.cc) as tables and a
figure, for docs/VV_CONVERGENCE.md. Standard library only.

  python3 tools/vv_convergence_report.py docs/data/vv_convergence.csv docs/figures/vv_convergence.svg

Prints, in Markdown: the per-grid table at every recorded horizon; per refined axis, the
successive differences at the last horizon, the observed order and the Richardson
extrapolation where three levels change monotonically (else the last difference as the
uncertainty); the growth rate of each quantity against the horizon on the base grid; and the
combined estimate (base + the sum of the per-axis corrections, the uncertainties added in
quadrature). Writes the figure: the rear bound and the slice volume against τ, one line per grid.
"""
import csv
import math
import sys

QUANTITIES = [("rear_p_ft", "rear p (ft)"), ("front_p_ft", "front p (ft)"),
              ("band_half_width_deg_at_p0", "band half-width at p = 0 (deg)"),
              ("slice_volume_ft2_rad", "slice volume (ft²·rad)")]
# The quantity that measures each axis's resolution (its cell), to order the levels.
AXIS_NODES = {"xy": "x_nodes", "psi": "psi_nodes", "vp": "vp_nodes", "ve": "ve_nodes"}


def label(row):
    return (f"{row['x_nodes']}×{row['y_nodes']}×{row['psi_nodes']} × {row['vp_nodes']}×{row['ve_nodes']}, "
            f"δ = {float(row['delta_deg']):g}°")


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in ("tau_s", "seconds", "rear_p_ft", "front_p_ft", "band_half_width_deg_at_p0", "slice_volume_ft2_rad",
                  "delta_deg"):
            r[k] = float(r[k])
        for k in ("x_nodes", "y_nodes", "psi_nodes", "vp_nodes", "ve_nodes", "nodes", "steps"):
            r[k] = int(r[k])
    return rows


def fmt(q, v):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    return f"{v:.4g}" if q == "slice_volume_ft2_rad" else f"{v:.1f}" if q.endswith("_ft") else f"{v:.2f}"


def grids(rows):
    """The grids in the order first met, each with its rows by τ."""
    out = {}
    for r in rows:
        out.setdefault(label(r), []).append(r)
    return out


def richardson(levels, q):
    """levels: rows at the last τ, coarse to fine (three). Returns (estimate, uncertainty, order)."""
    f1, f2, f3 = (lv[q] for lv in levels)
    n = [lv[AXIS_NODES[levels[0]["axis"]]] - 1 for lv in levels]  # cells along the axis
    d12, d23 = f2 - f1, f3 - f2
    if d12 == 0 or d23 == 0 or (d12 > 0) != (d23 > 0) or abs(d23) >= abs(d12):
        return f3, abs(d23), None  # not monotone and contracting: the last change is the uncertainty
    r = n[2] / n[1]
    order = math.log(abs(d12 / d23)) / math.log(n[1] / n[0]) if n[1] != n[0] else None
    if order is None or order <= 0:
        return f3, abs(d23), None
    estimate = f3 + d23 / (r ** order - 1.0)
    return estimate, abs(estimate - f3), order


def main():
    rows = load(sys.argv[1])
    figure = sys.argv[2] if len(sys.argv) > 2 else None
    by_grid = grids(rows)
    last_tau = max(r["tau_s"] for r in rows)
    print("| grid | nodes | τ (s) | " + " | ".join(name for _, name in QUANTITIES) + " | edge | wall (s) |")
    print("|---|---|---|" + "---|" * len(QUANTITIES) + "---|---|")
    for name, rs in by_grid.items():
        for r in rs:
            edge = ("rear " if r["rear_at_edge"] == "1" else "") + ("front" if r["front_at_edge"] == "1" else "")
            print(f"| {name} | {r['nodes']:,} | {r['tau_s']:g} | " +
                  " | ".join(fmt(q, r[q]) for q, _ in QUANTITIES) + f" | {edge or '—'} | {r['seconds']:.0f} |")
    base = [r for r in rows if r["axis"] == "base" and r["tau_s"] == last_tau][0]
    print(f"\nPer axis at τ = {last_tau:g} s (base grid {label(base)}):\n")
    print("| axis | quantity | levels (coarse → fine) | differences | order | estimate | uncertainty |")
    print("|---|---|---|---|---|---|---|")
    corrections = {q: [] for q, _ in QUANTITIES}
    for axis in ("xy", "psi", "vp", "ve", "delta"):
        levels = [r for r in rows if r["tau_s"] == last_tau and r["axis"] in (axis, "base")]
        if axis == "delta":
            levels = [r for r in rows if r["tau_s"] == last_tau and
                      (r["axis"] == "delta" or r["axis"] == "base")]
            levels.sort(key=lambda r: -r["delta_deg"])
        else:
            levels.sort(key=lambda r: r[AXIS_NODES[axis]])
        if len(levels) < 2:
            continue
        for q, name in QUANTITIES:
            values = [lv[q] for lv in levels]
            diffs = [b - a for a, b in zip(values, values[1:])]
            if axis != "delta" and len(levels) == 3:
                est, unc, order = richardson([dict(lv, axis=axis) for lv in levels], q)
            else:
                est, unc, order = values[-1], abs(diffs[-1]), None
            if axis != "delta":
                corrections[q].append((est - base[q], unc))
            print(f"| {axis} | {name} | " + ", ".join(fmt(q, v) for v in values) + " | " +
                  ", ".join(fmt(q, d) for d in diffs) + f" | {'—' if order is None else f'{order:.2f}'} | "
                  f"{fmt(q, est)} | {fmt(q, unc)} |")
    print(f"\nCombined (base + Σ per-axis corrections, uncertainties in quadrature), τ = {last_tau:g} s:\n")
    for q, name in QUANTITIES:
        shift = sum(c for c, _ in corrections[q])
        unc = math.sqrt(sum(u * u for _, u in corrections[q]))
        print(f"- {name}: {fmt(q, base[q] + shift)} ± {fmt(q, unc)} (base {fmt(q, base[q])})")
    print("\nGrowth with the horizon on the base grid (change per second of τ):\n")
    base_rows = by_grid[label(base)]
    for q, name in QUANTITIES:
        rates = [f"{a['tau_s']:g}–{b['tau_s']:g} s: {(b[q] - a[q]) / (b['tau_s'] - a['tau_s']):+.3g}"
                 for a, b in zip(base_rows, base_rows[1:])]
        print(f"- {name}: " + "; ".join(rates))
    if figure:
        draw(by_grid, figure)


def draw(by_grid, path):
    width, height, pad = 860, 360, 60
    panels = [("rear_p_ft", "rear p (ft)"), ("slice_volume_ft2_rad", "slice volume (ft²·rad)")]
    colors = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
              "#17becf", "#000000"]
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height + 40 + 18 * len(by_grid)}" '
           f'font-family="sans-serif" font-size="11">']
    pw = (width - 3 * pad) / 2
    taus = sorted({r["tau_s"] for rs in by_grid.values() for r in rs})
    for k, (q, title) in enumerate(panels):
        x0 = pad + k * (pw + pad)
        values = [r[q] for rs in by_grid.values() for r in rs if not math.isnan(r[q])]
        lo, hi = min(values), max(values)
        span = hi - lo or 1.0
        sx = lambda t: x0 + (t - taus[0]) / ((taus[-1] - taus[0]) or 1.0) * pw
        sy = lambda v: 20 + (1.0 - (v - lo) / span) * (height - 60)
        svg.append(f'<rect x="{x0}" y="20" width="{pw}" height="{height - 60}" fill="none" stroke="#888"/>')
        svg.append(f'<text x="{x0 + pw / 2}" y="14" text-anchor="middle">{title} against τ (s)</text>')
        for t in taus:
            svg.append(f'<text x="{sx(t)}" y="{height - 26}" text-anchor="middle">{t:g}</text>')
        for v in (lo, lo + span / 2, hi):
            svg.append(f'<text x="{x0 - 4}" y="{sy(v) + 4}" text-anchor="end">{v:.4g}</text>')
        for i, rs in enumerate(by_grid.values()):
            pts = " ".join(f"{sx(r['tau_s']):.1f},{sy(r[q]):.1f}" for r in rs if not math.isnan(r[q]))
            svg.append(f'<polyline points="{pts}" fill="none" stroke="{colors[i % len(colors)]}" stroke-width="1.5"/>')
    for i, name in enumerate(by_grid):
        y = height + 10 + 18 * i
        svg.append(f'<line x1="{pad}" y1="{y}" x2="{pad + 20}" y2="{y}" stroke="{colors[i % len(colors)]}" stroke-width="2"/>')
        svg.append(f'<text x="{pad + 26}" y="{y + 4}">{name}</text>')
    svg.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(svg) + "\n")


if __name__ == "__main__":
    main()
