#!/usr/bin/env python3
"""Plots render time against the number of lights from build/bench/many_lights's grid table
(Markdown on stdin or in a file) as an SVG: per-light adaptive at its defaults and at the target
error, and the light selection at its defaults and at the target.

  build/bench/many_lights --scenes none > grid.md
  bench/plot_many_lights.py grid.md docs/images/many_lights_scaling.svg
"""
import math
import sys


def rows(text):
    out = []
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 11 and cells[0].isdigit():
            out.append(cells)
    return out


def main():
    text = open(sys.argv[1]).read() if len(sys.argv) > 1 and sys.argv[1] != "-" else sys.stdin.read()
    path = sys.argv[2] if len(sys.argv) > 2 else "docs/images/many_lights_scaling.svg"
    data = rows(text)
    if not data:
        sys.exit("plot_many_lights: no grid table rows found")
    n = [int(r[0]) for r in data]
    series = [
        ("per-light adaptive, defaults", [float(r[1]) for r in data], "#888888", "6,4"),
        ("per-light adaptive at the target", [float(r[3]) for r in data], "#222222", ""),
        ("light selection, defaults", [float(r[5]) for r in data], "#d08020", "6,4"),
        ("light selection at the target", [float(r[7]) for r in data], "#c03010", ""),
    ]
    W, H, L, R, T, B = 640, 400, 70, 20, 20, 60
    xs = [math.log(v) for v in n]
    ys = [math.log(v) for _, s, _, _ in series for v in s if v > 0]
    x0, x1 = min(xs), max(xs)
    y0, y1 = math.floor(min(ys) / math.log(10)) * math.log(10), math.ceil(max(ys) / math.log(10)) * math.log(10)
    px = lambda v: L + (math.log(v) - x0) / (x1 - x0 or 1) * (W - L - R)
    py = lambda v: T + (y1 - math.log(v)) / (y1 - y0 or 1) * (H - T - B)
    svg = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" '
           'font-size="12"><rect width="100%%" height="100%%" fill="white"/>' % (W, H)]
    e = y0
    while e <= y1 + 1e-9:
        v = math.exp(e)
        svg.append('<line x1="%d" x2="%d" y1="%.1f" y2="%.1f" stroke="#ddd"/>' % (L, W - R, py(v), py(v)))
        svg.append('<text x="%d" y="%.1f" text-anchor="end">%g s</text>' % (L - 6, py(v) + 4, v))
        e += math.log(10)
    for v in n:
        svg.append('<text x="%.1f" y="%d" text-anchor="middle">%d</text>' % (px(v), H - B + 18, v))
    svg.append('<text x="%d" y="%d" text-anchor="middle">lights</text>' % ((L + W - R) / 2, H - B + 36))
    for k, (name, values, colour, dash) in enumerate(series):
        pts = " ".join("%.1f,%.1f" % (px(a), py(b)) for a, b in zip(n, values) if b > 0)
        svg.append('<polyline fill="none" stroke="%s" stroke-width="2" stroke-dasharray="%s" points="%s"/>'
                   % (colour, dash, pts))
        svg.append('<text x="%d" y="%d" fill="%s">%s</text>' % (L + 10, T + 14 + 16 * k, colour, name))
    svg.append("</svg>")
    open(path, "w").write("\n".join(svg) + "\n")
    print("wrote", path)


if __name__ == "__main__":
    main()
