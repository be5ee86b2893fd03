#!/usr/bin/env python3
"""Draws docs/figures/levelset_partition.svg from the CSVs of `capture_study band`.

Panel (a): the heading band on the p axis (q = 0; thesis Fig 9): the level-set band (the run
of V <= 0 through psi = 0 at each X node) against the backward-integration partition's bins
(first q = 0 crossings of optimal and singular-arc trajectories), with both p intervals.
Panel (b): the p-q projection (Fig 10): level-set cells where some heading captures
(min over psi of V <= 0) against the partition's polygon (x_DS trajectory, its mirror and the
contour arc). Python 3 standard library only.

usage: tools/levelset_figure.py [docs/data/levelset_band.csv] [docs/figures/levelset_partition.svg]
"""
import csv
import sys

import svg_plot

band_path = sys.argv[1] if len(sys.argv) > 1 else "docs/data/levelset_band.csv"
out = sys.argv[2] if len(sys.argv) > 2 else "docs/figures/levelset_partition.svg"
projection_path = band_path.replace(".csv", "_projection.csv")

band = list(csv.DictReader(open(band_path)))
projection = list(csv.DictReader(open(projection_path)))
W, H, M = 1100, 520, 80
figure = svg_plot.Figure(W, H, M, xlabel_dy=18, ylabel_dx=14, title_y=16)
svg, panel = figure.svg, figure.panel


def rows(source):
    return [r for r in band if r["source"] == source]


# (a) the heading band.
sx, sy = panel(0, W / 2, (-2600, 2200), (-45, 45), "p (ft), q = 0", "relative heading ψ (deg)",
               "(a) heading band on the p axis (Fig 9)")
ls = sorted(rows("levelset"), key=lambda r: float(r["p_ft"]))
upper = [(float(r["p_ft"]), float(r["heading_max_deg"])) for r in ls]
lower = [(float(r["p_ft"]), float(r["heading_min_deg"])) for r in ls]
poly = " ".join(f"{sx(p):.1f},{sy(h):.1f}" for p, h in upper + lower[::-1])
svg.append(f'<polygon points="{poly}" fill="#9ecae1" fill-opacity="0.6" stroke="#3182bd"/>')
for r in rows("partition"):
    p, lo, hi = float(r["p_ft"]), float(r["heading_min_deg"]), float(r["heading_max_deg"])
    svg.append(f'<line x1="{sx(p):.1f}" y1="{sy(lo):.1f}" x2="{sx(p):.1f}" y2="{sy(hi):.1f}" stroke="#d62728" stroke-width="2"/>')
for source, colour, dash in (("interval_partition", "#d62728", "6,3"), ("interval_levelset", "#3182bd", "2,2")):
    for r in rows(source):
        p = float(r["p_ft"])
        svg.append(f'<line x1="{sx(p):.1f}" y1="{sy(-45):.1f}" x2="{sx(p):.1f}" y2="{sy(45):.1f}" stroke="{colour}" stroke-dasharray="{dash}"/>')
lx, ly = sx(-2600), 34  # the legend, above the axes
svg.append(f'<rect x="{lx:.1f}" y="{ly - 9:.1f}" width="14" height="10" fill="#9ecae1" stroke="#3182bd"/><text x="{lx + 20:.1f}" y="{ly:.1f}">level set, V ≤ 0 (41×61×181, δ = 2°)</text>')
svg.append(f'<line x1="{lx:.1f}" y1="{ly + 12:.1f}" x2="{lx + 14:.1f}" y2="{ly + 12:.1f}" stroke="#d62728" stroke-width="2"/><text x="{lx + 20:.1f}" y="{ly + 16:.1f}">backward-integration partition (bins)</text>')
svg.append(f'<text x="{lx:.1f}" y="{ly + 32:.1f}">dashed: the p intervals (red x_DS, x_PB; blue level set)</text>')

# (b) the p-q projection.
sx, sy = panel(W / 2, W / 2, (-4000, 4000), (-6000, 6000), "p (ft)", "q (ft)", "(b) p–q projection (Fig 10)")
cells = [r for r in projection if r["source"] == "levelset"]
ps = sorted({float(r["p_ft"]) for r in cells})
qs = sorted({float(r["q_ft"]) for r in cells})
dp = ps[1] - ps[0]
dq = qs[1] - qs[0]
for r in cells:
    p, q, v = float(r["p_ft"]), float(r["q_ft"]), float(r["value_ft"])
    if v <= 0 and -4000 <= p <= 4000:
        svg.append(f'<rect x="{sx(p - dp / 2):.1f}" y="{sy(q + dq / 2):.1f}" width="{sx(p + dp / 2) - sx(p - dp / 2):.2f}" '
                   f'height="{sy(q - dq / 2) - sy(q + dq / 2):.2f}" fill="#9ecae1"/>')
outline = [(float(r["p_ft"]), float(r["q_ft"])) for r in projection if r["source"] == "partition"]
if outline:
    svg.append('<polyline points="' + " ".join(f"{sx(p):.1f},{sy(q):.1f}" for p, q in outline + outline[:1]) +
               '" fill="none" stroke="#d62728" stroke-width="2"/>')
figure.write(out)
print(f"wrote {out}")
