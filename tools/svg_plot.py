"""The SVG plotting helpers the figure scripts share (tools/vv_figure.py,
tools/levelset_figure.py): a white W x H document and framed axes panels with five tick
intervals, axis labels and a title. Python 3 standard library only.
"""


class Figure:
    """An SVG document being built: `svg` is its list of elements (append to it), `write`
    closes and saves it. The label offsets (px) are the figure's own layout: `xlabel_dy`
    above the bottom edge, `ylabel_dx` right of the panel's left edge, the title at
    `title_y` (default: 20 above the axes)."""

    def __init__(self, width, height, margin, xlabel_dy=15, ylabel_dx=12, title_y=None):
        self.W, self.H, self.M = width, height, margin
        self.xlabel_dy, self.ylabel_dx = xlabel_dy, ylabel_dx
        self.title_y = margin - 20 if title_y is None else title_y
        self.svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" font-size="12">',
                    '<rect width="100%" height="100%" fill="white"/>']

    def panel(self, x0, w, xr, yr, xlabel, ylabel, title):
        """Draws a panel of width w from x = x0 with data ranges xr, yr; returns the data ->
        pixel maps (sx, sy)."""
        svg, H, M = self.svg, self.H, self.M
        (a, b), (c, d) = xr, yr
        sx = lambda x: x0 + M + (x - a) / (b - a) * (w - 1.5 * M)
        sy = lambda y: H - M - (y - c) / (d - c) * (H - 2 * M)
        svg.append(f'<rect x="{sx(a):.1f}" y="{sy(d):.1f}" width="{sx(b) - sx(a):.1f}" height="{sy(c) - sy(d):.1f}" fill="none" stroke="black"/>')
        for k in range(6):
            xv, yv = a + (b - a) * k / 5, c + (d - c) * k / 5
            svg.append(f'<text x="{sx(xv):.1f}" y="{sy(c) + 15:.1f}" text-anchor="middle">{xv:.0f}</text>')
            svg.append(f'<text x="{sx(a) - 4:.1f}" y="{sy(yv) + 4:.1f}" text-anchor="end">{yv:.0f}</text>')
        ly = x0 + self.ylabel_dx
        svg.append(f'<text x="{(sx(a) + sx(b)) / 2:.1f}" y="{H - self.xlabel_dy}" text-anchor="middle">{xlabel}</text>')
        svg.append(f'<text x="{ly}" y="{H / 2}" transform="rotate(-90 {ly} {H / 2})" text-anchor="middle">{ylabel}</text>')
        svg.append(f'<text x="{(sx(a) + sx(b)) / 2:.1f}" y="{self.title_y}" text-anchor="middle" font-weight="bold">{title}</text>')
        return sx, sy

    def write(self, path):
        """Closes the document and writes it to `path`."""
        self.svg.append("</svg>")
        with open(path, "w") as f:
            f.write("\n".join(self.svg) + "\n")
