"""What every figure uses: an Agg figure, saved atomically, and 2-D sections of polytopes.

Examples
--------
>>> polygon_2d([[1, 0], [0, 1]], [-1, -1], [1, 1]).shape
(4, 2)
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .atomic import atomic_write_bytes

__all__ = ["figure", "save_figure", "polygon_2d", "section_2d", "mpl_polygon", "COLORS", "SAFE_COLOR"]

#: the colours of the stages, the states, the regions (in turn)
COLORS = ["tab:blue", "tab:orange", "tab:purple", "tab:red", "tab:brown", "tab:cyan",
          "tab:pink", "tab:olive", "tab:gray"]
#: the colour of safe sets
SAFE_COLOR = "tab:green"


def figure(w: float, h: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    # fixed margins: constrained/tight layout would cost an extra draw per figure
    fig = Figure(figsize=(w, h), dpi=110)
    FigureCanvasAgg(fig)
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.1, top=0.9, hspace=0.42, wspace=0.22)
    return fig


def save_figure(fig, path: Path) -> None:
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    atomic_write_bytes(path, buf.getvalue())


def polygon_2d(A, lower, upper) -> np.ndarray | None:
    """Vertices (V, 2), counter-clockwise, of ``{y in R^2 : lower <= A y <= upper}``; None if empty.

    ``A`` has shape (k, 2).
    """
    A = np.asarray(A, float)
    lo = np.asarray(lower, float)
    hi = np.asarray(upper, float)
    # half-planes  a y <= b
    H = np.vstack([A, -A])
    b = np.concatenate([hi, -lo])
    pts = []
    for i in range(len(H)):
        for j in range(i + 1, len(H)):
            M = np.array([H[i], H[j]])
            if abs(np.linalg.det(M)) < 1e-12:
                continue
            y = np.linalg.solve(M, [b[i], b[j]])
            if np.all(H @ y <= b + 1e-9 * (1 + np.abs(b))):
                pts.append(y)
    if len(pts) < 3:
        return None
    P = np.unique(np.round(np.array(pts), 12), axis=0)
    c = P.mean(axis=0)
    ang = np.arctan2(P[:, 1] - c[1], P[:, 0] - c[0])
    return P[np.argsort(ang)]


def section_2d(poly, dims=(0, 1)) -> np.ndarray | None:
    """The polygon of ``poly`` in the plane of states ``dims`` if its rows separate; else None."""
    if poly is None:
        return None
    A = np.asarray(poly.A, float)
    others = [j for j in range(A.shape[1]) if j not in dims]
    on_plane = np.any(A[:, list(dims)] != 0, axis=1)
    mixed = on_plane & (np.any(A[:, others] != 0, axis=1) if others else False)
    if np.any(mixed) or not np.any(on_plane):
        return None
    return polygon_2d(A[on_plane][:, list(dims)], np.asarray(poly.lower)[on_plane],
                      np.asarray(poly.upper)[on_plane])


def mpl_polygon(coords, **kw):
    from matplotlib.patches import Polygon as MplPolygon

    return MplPolygon(np.asarray(coords)[:, :2], closed=True, **kw)
