"""Draw docs/img/architecture.svg: the data flow from clicks to orthophoto, and the layers of core/.

Run ``python -m scripts.draw_architecture`` after changing the layout; the picture is plain SVG
(no dependencies), the same content as the text diagram in docs/architecture.md.
"""

from __future__ import annotations

import html
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "docs", "img", "architecture.svg")

W, H = 980, 760
COLOURS = {"ui": "#dbe9f8", "provider": "#fbe3c8", "core": "#dff0d8", "file": "#f2f2f2", "sensor": "#efe0f5"}

# (key, x, y, width, height, kind, title, lines)
BOXES = [
    (
        "clicks",
        20,
        20,
        300,
        78,
        "ui",
        "Clicks (ui/)",
        ["Fiducials dock: marks on the scan", "Ground control dock: GCPs on scan + map"],
    ),
    ("session", 20, 150, 300, 62, "ui", "ui/session.py", ["live orientation, undo, autosave"]),
    (
        "project",
        400,
        132,
        270,
        98,
        "core",
        "core/project/",
        [
            "document: <scan>.rpcortho.json",
            "orientation.solve_project()",
            "exchange: .points, CSV, camera JSON",
        ],
    ),
    (
        "frame",
        720,
        132,
        240,
        98,
        "core",
        "core/frame/",
        ["interior (fiducials → IO)", "camera, lens; resection (GCPs → EO)", "sensor.FrameSensor"],
    ),
    ("pushbroom", 720, 262, 240, 62, "core", "core/pushbroom/", ["metadata JSON → line-of-sight model"]),
    (
        "sensor",
        400,
        268,
        270,
        50,
        "sensor",
        "core.sensor.SensorModel",
        ["ground (lon, lat, h) ↔ pixel (col, row)"],
    ),
    (
        "genrpc",
        20,
        360,
        300,
        62,
        "provider",
        "provider/generate_rpc_vrt.py",
        ["Generate RPC VRT (+ push-broom, batch)"],
    ),
    (
        "rpc",
        400,
        352,
        270,
        98,
        "core",
        "core/rpc/",
        [
            "fit: terrain-independent grid",
            "io: write_vrt, verify_with_gdal",
            "reverse RPC; refine (with GCPs)",
        ],
    ),
    ("report", 720, 370, 240, 62, "core", "core/report/", ["JSON + HTML + residual SVG"]),
    ("vrt", 400, 478, 270, 34, "file", "<scan>.vrt with RPCs", []),
    (
        "ortho_alg",
        20,
        546,
        300,
        62,
        "provider",
        "provider/orthorectify.py",
        ["Orthorectify (any RPC raster)"],
    ),
    (
        "ortho",
        400,
        546,
        270,
        98,
        "core",
        "core/ortho/",
        [
            "planner: inputs, DEM heights",
            "DEM grid or verified -et (≤ 0.05 px)",
            "warp: gdal.Warp, overviews, checks",
        ],
    ),
    ("orthophoto", 720, 614, 240, 34, "file", "<scan>_ortho.tif", []),
    (
        "files",
        20,
        672,
        940,
        50,
        "core",
        "core/files/, core/geodesy.py, core/errors.py: used by all of core/",
        [
            "atomic writes and temporary files, GDAL errors, output paths checked by file identity; "
            "CRSs, ENU frames, geoid heights"
        ],
    ),
]

# (from, side, to, side, label, label dx, label dy); sides: l r t b (the middle of that side)
ARROWS = [
    ("clicks", "b", "session", "t", "marks, GCPs, camera, DEM, CRS", 8, 4),
    ("session", "r", "project", "l", "autosave,", -36, -8),
    ("session", "r", "project", "l", "solve", -36, 16),
    ("project", "r", "frame", "l", "IO, EO", -18, -8),
    ("frame", "b", "sensor", "t", "", 0, 0),
    ("pushbroom", "l", "sensor", "r", "", 0, 0),
    ("session", "b", "genrpc", "t", "run as a task", 8, 0),
    ("genrpc", "r", "rpc", "l", "", 0, 0),
    ("sensor", "b", "rpc", "t", "fit against the model", 8, 4),
    ("rpc", "r", "report", "l", "report", -18, -8),
    ("rpc", "b", "vrt", "t", "", 0, 0),
    ("genrpc", "b", "ortho_alg", "t", "", 0, 0),
    ("ortho_alg", "r", "ortho", "l", "", 0, 0),
    ("vrt", "b", "ortho", "t", "RPCs + DEM", 8, 4),
    ("ortho", "r", "orthophoto", "t", "", 0, 0),
    ("ortho", "r", "report", "b", "ortho row", 8, -30),
]


def _box(key):
    for b in BOXES:
        if b[0] == key:
            return b
    raise KeyError(key)


def _anchor(box, side: str) -> tuple[float, float]:
    """The middle of one side of `box`: l, r, t or b."""
    _, x, y, w, h, *_ = box
    return {"l": (x, y + h / 2), "r": (x + w, y + h / 2), "t": (x + w / 2, y), "b": (x + w / 2, y + h)}[side]


def _line(x1: float, y1: float, x2: float, y2: float) -> str:
    return f'<line x1="{x1:.0f}" y1="{y1:.0f}" x2="{x2:.1f}" y2="{y2:.1f}" stroke="#444" stroke-width="1.5"/>'


def _arrow(x1: float, y1: float, x2: float, y2: float) -> list[str]:
    """A line with a filled arrowhead at (x2, y2) (a polygon: every renderer draws it)."""
    length = max(((x2 - x1) ** 2 + (y2 - y1) ** 2) ** 0.5, 1e-9)
    ux, uy = (x2 - x1) / length, (y2 - y1) / length
    bx, by = x2 - 9 * ux, y2 - 9 * uy
    head = f"{x2:.0f},{y2:.0f} {bx - 4 * uy:.1f},{by + 4 * ux:.1f} {bx + 4 * uy:.1f},{by - 4 * ux:.1f}"
    return [
        _line(x1, y1, bx, by),
        f'<polygon points="{head}" fill="#444"/>',
    ]


def svg() -> str:
    esc = html.escape
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" '
        'font-family="sans-serif" font-size="12">',
        f'<rect width="{W}" height="{H}" fill="#ffffff"/>',
    ]
    for _key, x, y, w, h, kind, title, lines in BOXES:
        out.append(
            f'<rect x="{x}" y="{y}" width="{w}" height="{h}" rx="6" fill="{COLOURS[kind]}" stroke="#555"/>'
        )
        out.append(f'<text x="{x + 8}" y="{y + 18}" font-weight="bold">{esc(title)}</text>')
        for i, line in enumerate(lines):
            out.append(f'<text x="{x + 8}" y="{y + 36 + 17 * i}">{esc(line)}</text>')
    for a, side_a, b, side_b, label, dx, dy in ARROWS:
        x1, y1 = _anchor(_box(a), side_a)
        x2, y2 = _anchor(_box(b), side_b)
        if side_b in "lr" and side_a in "tb":  # down, then across
            out.append(_line(x1, y1, x1, y2))
            x1, y1 = x1, y2
        elif side_b in "tb" and side_a in "lr":  # across, then up or down
            out.append(_line(x1, y1, x2, y1))
            x1, y1 = x2, y1
        out.extend(_arrow(x1, y1, x2, y2))
        if label:
            tx, ty = (x1 + x2) / 2 + dx, (y1 + y2) / 2 + dy
            out.append(f'<text x="{tx:.0f}" y="{ty:.0f}" font-size="11" fill="#333">{esc(label)}</text>')
    legend = [("ui", "ui/ (docks, Qt)"), ("provider", "provider/ (Processing)"), ("core", "core/ (no QGIS)")]
    for i, (kind, text) in enumerate(legend + [("sensor", "the protocol"), ("file", "a file on disk")]):
        x = 20 + 190 * i
        out.append(
            f'<rect x="{x}" y="{H - 26}" width="14" height="14" fill="{COLOURS[kind]}" stroke="#555"/>'
        )
        out.append(f'<text x="{x + 20}" y="{H - 15}">{esc(text)}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def main() -> int:
    os.makedirs(os.path.dirname(OUT), exist_ok=True)
    with open(OUT, "w", encoding="utf-8") as f:
        f.write(svg())
    print(OUT)
    return 0


if __name__ == "__main__":
    sys.exit(main())
