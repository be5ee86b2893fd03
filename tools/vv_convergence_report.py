#!/usr/bin/env python3
"""The convergence study of the 5-D capture region (bench/vv_convergence.cc) as tables and a
figure, for docs/VV_CONVERGENCE.md. Standard library only.

  python3 tools/vv_convergence_report.py docs/data/vv_convergence*.csv docs/figures/vv_convergence.svg [--tau 30]

Prints, in Markdown: the per-grid table at every recorded horizon; per refined axis, the
successive differences at the last horizon, the observed order and the Richardson
extrapolation where three levels change monotonically (else the last difference as the
uncertainty); the growth rate of each quantity against the horizon on the base grid; and the
combined estimate (base + the sum of the per-axis corrections, the uncertainties added in
quadrature). Writes the figure: the rear bound and the slice volume against τ, one line per grid.
"""
import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import svg_plot  # noqa: E402

QUANTITIES = [("rear_p_ft", "rear p (ft)"), ("front_p_ft", "front p (ft)"),
              ("band_half_width_deg_at_p0", "band half-width at p = 0 (deg)"),
              ("slice_volume_ft2_rad", "slice volume (ft²·rad)")]
# The quantity that measures each axis's resolution (its cell), to order the levels.
AXIS_NODES = {"xy": "x_nodes", "psi": "psi_nodes", "vp": "vp_nodes", "ve": "ve_nodes"}


def label(row):
    window = ""
    if float(row.get("psi_half_deg", 90)) != 90 or float(row.get("y_half_ft", 6000)) != 6000:
        window = f", |ψ| ≤ {float(row['psi_half_deg']):g}°, |Y| ≤ {float(row['y_half_ft']):g} ft"
    return (f"{row['x_nodes']}×{row['y_nodes']}×{row['psi_nodes']} × {row['vp_nodes']}×{row['ve_nodes']}, "
            f"δ = {float(row['delta_deg']):g}°{window}")


def md(text):
    """`text` for a Markdown table cell (its | escaped)."""
    return text.replace("|", "\\|")


def load(paths):
    rows = []
    for path in paths:
        with open(path, newline="") as f:
            rows += list(csv.DictReader(f))
    for r in rows:
        for k in ("tau_s", "seconds", "rear_p_ft", "front_p_ft", "band_half_width_deg_at_p0", "slice_volume_ft2_rad",
                  "delta_deg"):
            r[k] = float(r[k])
        for k in ("x_nodes", "y_nodes", "psi_nodes", "vp_nodes", "ve_nodes", "nodes", "steps"):
            r[k] = int(r[k])
    # A grid and τ met in two files (the long run repeats the base grid's first 40 s, bit for
    # bit): one row, the one that records the faces reached.
    unique = {}
    for r in rows:
        key = (label(r), r["tau_s"])
        recorded = lambda row: row.get("edges_reached") not in (None, "not_recorded")
        if key not in unique or (not recorded(unique[key]) and recorded(r)):
            unique[key] = r
    return list(unique.values())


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
    # Conservative: never less than the last change (two refinements fix an order only
    # roughly; an order far above the schemes' says the coarse level is not yet asymptotic).
    return estimate, max(abs(estimate - f3), abs(d23)), order


def main():
    args = sys.argv[1:]
    csvs = [a for a in args if a.endswith(".csv")]
    svgs = [a for a in args if a.endswith(".svg")]
    # --tau T: the horizon the per-axis analysis reads (default: the study's last one).
    tau_arg = float(args[args.index("--tau") + 1]) if "--tau" in args else None
    rows = load(csvs)
    figure = svgs[0] if svgs else None
    by_grid = grids(rows)
    study_taus = [r["tau_s"] for r in rows if r["axis"] != "base"] or [r["tau_s"] for r in rows]
    last_tau = tau_arg if tau_arg is not None else max(study_taus)
    print("| grid | nodes | τ (s) | " + " | ".join(name for _, name in QUANTITIES) +
          " | 5-D faces reached | wall (s) |")
    print("|---|---|---|" + "---|" * len(QUANTITIES) + "---|---|")
    for name, rs in by_grid.items():
        for r in rs:
            edges = r.get("edges_reached")
            # "not_recorded": rows computed before the tool wrote the faces.
            edges = "not recorded" if edges in (None, "not_recorded") else (edges.replace(";", ", ") or "none")
            print(f"| {md(name)} | {r['nodes']:,} | {r['tau_s']:g} | " +
                  " | ".join(fmt(q, r[q]) for q, _ in QUANTITIES) + f" | {edges} | {r['seconds']:.0f} |")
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
    windows = [r for r in rows if r["axis"].endswith("_window") or r["axis"] == "wide_box"]
    if windows:
        print("\nWindows (the base spacing on a smaller box, or the wider box X [−11000, 1000]) against the base "
              "grid, same τ:\n")
        print("| window | nodes (base 602,175) | τ (s) | " + " | ".join(f"Δ {name}" for _, name in QUANTITIES) + " |")
        print("|---|---|---|" + "---|" * len(QUANTITIES))
        for w in windows:
            ref = [r for r in rows if r["axis"] == "base" and r["tau_s"] == w["tau_s"]]
            if not ref:
                continue
            print(f"| {md(label(w))} | {w['nodes']:,} | {w['tau_s']:g} | " +
                  " | ".join(fmt(q, w[q] - ref[0][q]) for q, _ in QUANTITIES) + " |")
    print("\nGrowth with the horizon on the base grid (change per second of τ):\n")
    base_rows = sorted({r["tau_s"]: r for r in rows if r["axis"] == "base"}.values(), key=lambda r: r["tau_s"])
    for q, name in QUANTITIES:
        rates = [f"{a['tau_s']:g}–{b['tau_s']:g} s: {(b[q] - a[q]) / (b['tau_s'] - a['tau_s']):+.3g}"
                 for a, b in zip(base_rows, base_rows[1:])]
        print(f"- {name}: " + "; ".join(rates))
    if figure:
        draw(by_grid, figure)


def draw(by_grid, path):
    """Two panels against τ: the rear bound and the slice volume, one line per grid (the
    legend below the panels)."""
    colours = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
               "#17becf", "#000000", "#aa3377", "#44aa99"]
    W, H, M = 1000, 420, 55
    legend_rows = (len(by_grid) + 1) // 2
    figure = svg_plot.Figure(W, H, M)
    taus = sorted({r["tau_s"] for rs in by_grid.values() for r in rs})
    panels = [("rear_p_ft", "rear p (ft)", "(a) p-axis rear bound"),
              ("slice_volume_ft2_rad", "volume (1e6 ft²·rad)", "(b) capture volume of the slice")]
    for k, (q, ylabel, title) in enumerate(panels):
        scale = 1e-6 if q == "slice_volume_ft2_rad" else 1.0
        values = [r[q] * scale for rs in by_grid.values() for r in rs if not math.isnan(r[q])]
        sx, sy = figure.panel(k * W / 2, W / 2, (taus[0], taus[-1]), (min(values), max(values)), "τ (s)", ylabel,
                              title)
        for i, rs in enumerate(by_grid.values()):
            pts = " ".join(f"{sx(r['tau_s']):.1f},{sy(r[q] * scale):.1f}" for r in rs if not math.isnan(r[q]))
            figure.svg.append(f'<polyline points="{pts}" fill="none" stroke="{colours[i % len(colours)]}" '
                              f'stroke-width="1.6"/>')
    # The legend, in two columns under the panels.
    figure.svg[0] = figure.svg[0].replace(f'height="{H}"', f'height="{H + 20 + 18 * legend_rows}"')
    for i, name in enumerate(by_grid):
        x, y = 60 + (i % 2) * W / 2, H + 10 + 18 * (i // 2)
        figure.svg.append(f'<line x1="{x}" y1="{y}" x2="{x + 24}" y2="{y}" stroke="{colours[i % len(colours)]}" '
                          f'stroke-width="2"/>')
        figure.svg.append(f'<text x="{x + 30}" y="{y + 4}">{name}</text>')
    figure.write(path)


if __name__ == "__main__":
    main()
