"""A workspace drawn on an axis: bounds, obstacles with their clearance, the convex cells and the
regions (``map.png`` and the campaigns' satisfaction map draw on it)."""

from __future__ import annotations


import numpy as np

from .figures import COLORS, mpl_polygon

__all__ = ["draw_workspace"]


def draw_workspace(ax, ws, *, cells: bool = True, regions: bool = True,
                   order: tuple[int, int] = (0, 1), zorder: float = 1.0) -> None:
    """Draw a workspace on ``ax``: its bounds, the obstacles (dark) with their clearance (light,
    dashed), optionally the convex cells and the region polygons.

    Used by ``map.png`` and by the campaign's satisfaction map.  ``order`` says which workspace
    coordinate is on the horizontal axis: ``(0, 1)`` (``ws.state_names`` as x, y) or ``(1, 0)``.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> from shapely.geometry import box
    >>> from ltlplan.workspace import Workspace
    >>> ws = Workspace.from_geometry((0, 1), ("px", "py"), (-5, 5, -5, 5), clearance=0.5,
    ...                              obstacles={"wall": box(-1, -5, 1, 3)}, regions={})
    >>> fig, ax = plt.subplots()
    >>> draw_workspace(ax, ws)
    >>> len(ax.patches) >= 3  # bounds, the inflated wall, the wall (and the cells)
    True
    >>> plt.close(fig)
    """
    o = list(order)

    def xy(coords):
        return np.asarray(coords)[:, :2][:, o]

    xmin, xmax, ymin, ymax = ws.bounds
    corners = np.array([(xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax)])
    ax.add_patch(mpl_polygon(corners[:, o], fill=False, edgecolor="black", linewidth=1.5,
                              zorder=zorder))
    if cells:
        for c in ws.cells:
            ax.add_patch(mpl_polygon(xy(c.polygon.exterior.coords), fill=False,
                                      edgecolor="#b0b0b0", linewidth=0.5, zorder=zorder))
    for k, poly in ws.inflated.items():
        ax.add_patch(mpl_polygon(xy(poly.exterior.coords), facecolor="#e0e0e0",
                                  edgecolor="#909090", linestyle="--", linewidth=0.8,
                                  zorder=zorder))
    for k, poly in ws.obstacles.items():
        ax.add_patch(mpl_polygon(xy(poly.exterior.coords), facecolor="#505050",
                                  edgecolor="black", linewidth=0.8, zorder=zorder))
    if not regions:
        return
    for i, (k, poly) in enumerate(sorted(ws.regions.items())):
        if poly.is_empty or poly.area >= 0.999 * (xmax - xmin) * (ymax - ymin):
            continue  # an arena as large as the bounds says nothing on the map
        color = COLORS[i % len(COLORS)]
        for g in getattr(poly, "geoms", [poly]):
            ax.add_patch(mpl_polygon(xy(g.exterior.coords), facecolor=color, alpha=0.25,
                                      edgecolor=color, linewidth=1.0, zorder=zorder))
        c = xy([poly.representative_point().coords[0]])[0]
        ax.annotate(k, (c[0], c[1]), ha="center", va="center", fontsize=8, color=color,
                    zorder=zorder)
