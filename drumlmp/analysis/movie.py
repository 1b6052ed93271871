"""A moving Fig. 1: every production frame projected on x-y in the lab frame, surface grains
blue and interior grains red as in :func:`drumlmp.analysis.figures.fig1_snapshot`, each frame
stamped with its time, as an animated GIF (matplotlib's Pillow writer: no ffmpeg needed).

Small enough for an e-mail: 352 x 352 pixels, at most MAX_FRAMES frames (longer runs are
shown every k-th frame), each frame reduced to a few colours. Frames are read one at a time
(:func:`drumlmp.analysis.frames.iter_frames`); the GIF writer keeps its compressed frames
until the end, at most MAX_FRAMES of them.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from drumlmp.analysis.figures import INTERIOR_RGBA, SURFACE_RGBA
from drumlmp.analysis.frames import FreeSurface, check_frames, counted_frames
from drumlmp.analysis.readers import DumpHeader, RunInfo

MOVIE_NAME = "fig1_movie.gif"
MAX_FRAMES = 200
FPS = 8
SIZE_INCHES, DPI = 4.4, 80  # 352 x 352 pixels
COLOURS = 16  # per frame: blue, red, black edges, white, grey, text and their blends


def _writer_class():
    """matplotlib's Pillow writer, each frame kept as a small palette image (not RGB)."""
    from matplotlib.animation import PillowWriter

    class PaletteWriter(PillowWriter):
        def grab_frame(self, **savefig_kwargs) -> None:
            super().grab_frame(**savefig_kwargs)
            self._frames[-1] = self._frames[-1].convert("RGB").quantize(COLOURS)

    return PaletteWriter


def frame_stride(n_frames: int, max_frames: int = MAX_FRAMES) -> int:
    """Show every k-th frame so that at most ``max_frames`` are drawn."""
    return max(1, math.ceil(n_frames / max_frames))


def write_movie(info: RunInfo, surface: FreeSurface, path: Path, *,
                header: DumpHeader | None = None, progress: bool = True,
                max_frames: int = MAX_FRAMES) -> int:
    """Draw the production frames of ``info``'s dump into the GIF ``path``; returns the
    number of frames drawn. ``surface``: the production free surface that tells surface
    grains from interior ones (:func:`drumlmp.analysis.frames.production_surface`)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.collections import EllipseCollection
    from matplotlib.figure import Figure

    header = header or check_frames(info)
    stride = frame_stride(header.n_frames, max_frames)
    fig = Figure(figsize=(SIZE_INCHES, SIZE_INCHES), constrained_layout=True)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    t = np.linspace(0, 2 * np.pi, 361)
    ax.plot(info.radius * np.cos(t), info.radius * np.sin(t), color="0.5", lw=1.0, ls="--")
    lim = info.radius + 1.0
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("x [d]", fontsize=8)
    ax.set_ylabel("y [d]", fontsize=8)
    ax.tick_params(labelsize=7)
    writer = _writer_class()(fps=FPS)
    drawn, coll = 0, None
    # setup/finish by hand, not writer.saving(): finish() after an error would write a GIF
    # (or fail on the empty list of frames) and hide the real error
    writer.setup(fig, str(path), DPI)
    for frame in counted_frames(info, header, "movie", progress, stride):
        order = np.argsort(frame.z)  # as Fig. 1: the front grains drawn last
        x, y, d = frame.x[order], frame.y[order], 2.0 * frame.radius[order]
        blue = surface.is_surface(x, y)
        colours = np.where(blue[:, None], [SURFACE_RGBA], [INTERIOR_RGBA])
        if coll is not None:
            coll.remove()
        coll = EllipseCollection(d, d, np.zeros_like(d), units="xy",
                                 offsets=np.column_stack([x, y]),
                                 offset_transform=ax.transData, facecolors=colours,
                                 edgecolors="k", linewidths=0.2)
        ax.add_collection(coll)
        ax.set_title(f"t = {frame.time:.4g} tau  ({int(blue.sum())} surface grains blue)\n"
                     f"R = {info.radius:g} d, Omega = {info.omega:g}/tau, "
                     f"A = {info.cohesion_A:g} mgd", fontsize=8)
        writer.grab_frame()
        drawn += 1
    writer.finish()
    return drawn


__all__ = ["MOVIE_NAME", "MAX_FRAMES", "frame_stride", "write_movie"]
