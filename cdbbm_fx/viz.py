# SPDX-License-Identifier: MIT
"""Pictures of the deformed sub-block system (off-screen pyvista; optional dependency).

Every sub-block is drawn as its own polygon, moved by its own affine field (scaled), so
gaps and overlaps between sub-blocks show as they are. Serial only.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from .context import SubBlockContext
from .fields import compute_stress
from .kinematics import evaluate_displacement

__all__ = ["create_subblock_grid", "screenshot_subblocks"]


def create_subblock_grid(
    ctx: SubBlockContext, unknowns: npt.NDArray[np.float64], scale: float = 1.0
) -> Any:
    """A pyvista ``UnstructuredGrid`` of the owned sub-blocks, deformed by ``scale``.

    Cell data: ``sigma_xx``, ``sigma_yy``, ``tau_xy`` [MPa]; point data: ``u`` [mm].
    """
    import pyvista

    if ctx.comm.size > 1:
        raise RuntimeError("create_subblock_grid is serial only: run the picture on one rank")
    topo = ctx.topology
    n = topo.num_owned
    poly = topo.polygons[:n]
    nv = poly.shape[1]
    pts = poly.reshape(-1, 2)
    a = np.repeat(ctx.cell_unknowns(unknowns)[:n], nv, axis=0)
    u = evaluate_displacement(pts, np.repeat(topo.centroids[:n], nv, axis=0), a)
    xyz = np.zeros((pts.shape[0], 3))
    xyz[:, :2] = pts + scale * u
    cells = np.hstack([np.full((n, 1), nv), np.arange(n * nv).reshape(n, nv)]).ravel()
    kind = pyvista.CellType.QUAD if nv == 4 else pyvista.CellType.TRIANGLE
    grid = pyvista.UnstructuredGrid(cells, np.full(n, kind), xyz)
    sigma = compute_stress(ctx, unknowns)[:n]
    for i, name in enumerate(("sigma_xx", "sigma_yy", "tau_xy")):
        grid.cell_data[name] = sigma[:, i]
    grid.point_data["u"] = np.column_stack([u, np.zeros(len(u))])
    return grid


def screenshot_subblocks(
    ctx: SubBlockContext,
    unknowns: npt.NDArray[np.float64],
    path: Path,
    *,
    scale: float = 1.0,
    field: str = "sigma_xx",
    title: str = "",
    window_size: tuple[int, int] = (1600, 500),
) -> Path:
    """Save an off-screen picture of the deformed sub-blocks coloured by ``field``."""
    import pyvista

    pyvista.OFF_SCREEN = True
    grid = create_subblock_grid(ctx, unknowns, scale)
    plotter = pyvista.Plotter(off_screen=True, window_size=list(window_size))
    plotter.add_mesh(grid, scalars=field, show_edges=True, edge_color="gray", line_width=0.5,
                     cmap="coolwarm", scalar_bar_args={"title": f"{field} [MPa]", "vertical": True,
                                      "position_x": 0.92, "position_y": 0.1})
    if title:
        plotter.add_text(title, font_size=10)
    plotter.view_xy()
    plotter.camera.tight(padding=0.05)
    plotter.screenshot(str(path))
    plotter.close()
    return path
