"""A moving Fig. 1: every production frame projected on x-y in the lab frame, surface grains
blue and interior grains red as in :func:`drumlmp.analysis.figures.fig1_snapshot`, each frame
stamped with its time, as an animated GIF (matplotlib's Pillow writer: no ffmpeg needed).

Small enough for an e-mail: 352 x 352 pixels, at most MAX_FRAMES frames (longer runs are
shown every k-th frame), each frame reduced to 16 colours. Frames are read one at a time
(:func:`drumlmp.analysis.frames.iter_frames`); the GIF writer keeps its compressed frames
until the end, at most MAX_FRAMES of them.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from drumlmp.analysis.figures import grain_collection
from drumlmp.analysis.frames import FreeSurface, check_frames, counted_frames
from drumlmp.analysis.readers import DumpHeader, RunInfo

MOVIE_NAME = "fig1_movie.gif"
MAX_FRAMES = 200
FPS = 8
SIZE_INCHES, DPI = 4.4, 80  # 352 x 352 pixels
COLOURS = 16  # per frame: blue, red, black edges, white, grey, text and their blends


def _writer_class():
    """matplotlib's Pillow writer fed from the canvas as it stands: each frame is drawn by
    blitting (the axes, ticks and drum once, the grains and title per frame) instead of a
    full savefig redraw with its layout pass, 5x less work; frames are kept as palette
    images (a quarter of RGB's memory)."""
    from matplotlib.animation import PillowWriter
    from PIL import Image

    class BlitWriter(PillowWriter):
        def grab_canvas(self) -> None:
            canvas = self.fig.canvas
            im = Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba(),
                                  "raw", "RGBA", 0, 1)
            # fast octree: 3x faster than the default median cut, alike at 16 colours
            self._frames.append(im.convert("RGB").quantize(COLOURS,
                                                           method=Image.Quantize.FASTOCTREE))

    return BlitWriter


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
    from matplotlib.figure import Figure

    header = header or check_frames(info)
    stride = frame_stride(header.n_frames, max_frames)
    fig = Figure(figsize=(SIZE_INCHES, SIZE_INCHES), dpi=DPI, constrained_layout=True)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    t = np.linspace(0, 2 * np.pi, 361)
    (drum,) = ax.plot(info.radius * np.cos(t), info.radius * np.sin(t), color="0.5", lw=1.0,
                      ls="--")
    lim = info.radius + 1.0
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("x [d]", fontsize=8)
    ax.set_ylabel("y [d]", fontsize=8)
    ax.tick_params(labelsize=7)

    def title(time: float, blue: int) -> str:
        return (f"t = {time:.4g} tau  ({blue} surface grains blue)\nR = {info.radius:g} d, "
                f"Omega = {info.omega:g}/tau, A = {info.cohesion_A:g} mgd")

    # lay out once with a title of the final size, then keep the layout and the background
    ax.set_title(title(0.0, 0), fontsize=8)
    canvas.draw()
    fig.set_layout_engine("none")
    ax.title.set_visible(False)
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    ax.title.set_visible(True)
    writer = _writer_class()(fps=FPS)
    writer.setup(fig, str(path), DPI)
    drawn = 0
    for frame in counted_frames(info, header, "movie", progress, stride):
        order = np.argsort(frame.z)  # as Fig. 1: the front grains drawn last
        x, y, d = frame.x[order], frame.y[order], 2.0 * frame.radius[order]
        blue = surface.is_surface(x, y)
        coll = grain_collection(ax, x, y, d, blue)
        ax.add_collection(coll, autolim=False)
        canvas.restore_region(background)
        ax.draw_artist(coll)
        ax.draw_artist(drum)  # the drum over the grains, as in Fig. 1
        ax.title.set_text(title(frame.time, int(blue.sum())))
        ax.draw_artist(ax.title)
        coll.remove()
        writer.grab_canvas()
        drawn += 1
    # finish(), which writes the GIF, only once every frame is in (an error before it
    # leaves no GIF to hide the real error)
    writer.finish()
    return drawn


__all__ = ["MOVIE_NAME", "MAX_FRAMES", "frame_stride", "write_movie"]
