#!/usr/bin/env python3
"""Draws docs/figures/vv_xds.svg from the CSV written by build/bench/vv_xds_dump docs/data.

Panel (a): the x_DS trajectories in the E-body (p, q) plane (ft): chapter VI (variable
velocity) and chapter V (constant velocity), with the P_K = 5/9 contour (a = 2000 ft)
and E at p = 5000 ft. Panel (b): the chapter VI speed history V_p, V_e (ft/s) against
t (s), with the Mach 0.9 limit and the corner speed. Python 3 standard library only.
"""
import csv
import math
import sys

import svg_plot

data = sys.argv[1] if len(sys.argv) > 1 else "docs/data"
out = sys.argv[2] if len(sys.argv) > 2 else "docs/figures/vv_xds.svg"


def read(name):
    with open(f"{data}/{name}") as f:
        return list(csv.DictReader(f))


vv, cv = read("vv_xds.csv"), read("cv_xds.csv")
W, H, M = 1000, 460, 55
figure = svg_plot.Figure(W, H, M)
svg, panel = figure.svg, figure.panel


def line(sx, sy, pts, colour, dash=""):
    d = " ".join(f"{sx(x):.1f},{sy(y):.1f}" for x, y in pts)
    svg.append(f'<polyline points="{d}" fill="none" stroke="{colour}" stroke-width="1.8" {dash}/>')


def label(sx, sy, x, y, text, colour="black"):
    svg.append(f'<text x="{sx(x):.1f}" y="{sy(y):.1f}" fill="{colour}">{text}</text>')


sx, sy = panel(0, W / 2, (-6000, 14000), (-4000, 10000), "p (ft)", "q (ft)", "(a) x_DS trajectories, E-body frame")
line(sx, sy, [(2000 * math.cos(t / 50 * math.pi), 4000 * math.sin(t / 50 * math.pi)) for t in range(101)], "grey")
line(sx, sy, [(float(r["p_ft"]), float(r["q_ft"])) for r in vv], "#c0392b")
line(sx, sy, [(float(r["p_ft"]), float(r["q_ft"])) for r in cv], "#2060c0", 'stroke-dasharray="5,3"')
svg.append(f'<circle cx="{sx(5000):.1f}" cy="{sy(0):.1f}" r="4" fill="black"/>')
label(sx, sy, 5200, -500, "E")
label(sx, sy, -2000, -3600, "P_K = 5/9 contour", "grey")
v0, c0 = vv[-1], cv[-1]
svg.append(f'<circle cx="{sx(float(v0["p_ft"])):.1f}" cy="{sy(0):.1f}" r="4" fill="#c0392b"/>')
svg.append(f'<circle cx="{sx(float(c0["p_ft"])):.1f}" cy="{sy(0):.1f}" r="4" fill="#2060c0"/>')
label(sx, sy, float(v0["p_ft"]) - 3500, -900, f'VV x_DS p = {float(v0["p_ft"]):.0f}', "#c0392b")
label(sx, sy, float(c0["p_ft"]) - 1500, -1500, f'CV x_DS p = {float(c0["p_ft"]):.0f}', "#2060c0")
label(sx, sy, -5500, 9200, "solid: variable velocity (ch. VI)", "#c0392b")
label(sx, sy, -5500, 8500, "dashed: constant velocity (ch. V)", "#2060c0")

sx, sy = panel(W / 2, W / 2, (-45, 0), (550, 950), "t (s)", "speed (ft/s)", "(b) chapter VI speed history on the x_DS trajectory")
line(sx, sy, [(float(r["t_s"]), float(r["vp_ft_s"])) for r in vv], "#c0392b")
line(sx, sy, [(float(r["t_s"]), float(r["ve_ft_s"])) for r in vv], "#2060c0")
line(sx, sy, [(-45, 933.246), (0, 933.246)], "grey", 'stroke-dasharray="4,3"')
line(sx, sy, [(-45, 844.595), (0, 844.595)], "grey", 'stroke-dasharray="1,3"')
label(sx, sy, -44, 920, "Mach 0.9 (933 ft/s)", "grey")
label(sx, sy, -44, 830, "corner speed (845 ft/s)", "grey")
label(sx, sy, -30, 700, "V_p", "#c0392b")
label(sx, sy, -20, 630, "V_e", "#2060c0")
figure.write(out)
print(out)
