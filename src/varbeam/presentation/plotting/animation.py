"""The beam in motion: MP4, GIF or a self-contained HTML page from a result.

Every frame is reconstructed from the stored generalized coordinates at the
frame's time (:func:`varbeam.run.stored.states_at`, exact at the sample
times, cubic Hermite between them) through the same recovery functions that make
the result's snapshots (:func:`varbeam.results.recovery.neutral_axis`,
:func:`~varbeam.results.recovery.bending_moment`, ...), on the system rebuilt from
the stored scenario (:func:`varbeam.run.stored.stored_system`).

One figure is built once; each frame only updates the data of its artists. MP4 is
written through imageio-ffmpeg's own ffmpeg binary, GIF with Pillow, HTML with
matplotlib's JavaScript player (:meth:`matplotlib.animation.Animation.to_jshtml`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np

from varbeam.assembly.system import AssembledSystem
from varbeam.parts.registry import part_of
from varbeam.results import recovery
from varbeam.results.files import atomic_write
from varbeam.results.result import SimulationResult
from varbeam.run.stored import states_at, stored_system

__all__ = [
    "FORMATS",
    "BeamAnimation",
    "animate",
    "animation_format",
    "frame_times",
]

#: File suffix -> what is written.
FORMATS: dict[str, str] = {
    ".mp4": "MP4 video (H.264, imageio-ffmpeg)",
    ".gif": "animated GIF (Pillow)",
    ".html": "self-contained HTML page (matplotlib's JavaScript player)",
}
#: GIF frame delays are whole centiseconds and browsers slow down delays below 20 ms.
GIF_MAX_FPS = 50.0
#: Frame size in pixels (multiples of 8: no rescaling by the H.264 encoder).
WIDTH, HEIGHT, DPI = 800, 600, 100
#: The plane's axes (left, bottom, width, height) in figure fractions.
_PLANE = (0.09, 0.36, 0.74, 0.57)

# the player's icons without the web font it loads (the page then works offline)
_HTML_ICONS = {
    "fa fa-minus": "&minus;",
    "fa fa-fast-backward": "&#x23EE;",
    "fa fa-step-backward": "|&#x25C0;",
    "fa fa-play fa-flip-horizontal": "&#x25C0;",
    "fa fa-pause": "&#x275A;&#x275A;",
    "fa fa-play": "&#x25B6;",
    "fa fa-step-forward": "&#x25B6;|",
    "fa fa-fast-forward": "&#x23ED;",
    "fa fa-plus": "+",
}


def animation_format(path: str | Path, option: str = "--output") -> str:
    """The format of an animation file from its suffix (``.mp4``, ``.gif``, ``.html``).

    Raises
    ------
    ValueError
        Naming the option, the file and the allowed suffixes.
    """
    suffix = Path(path).suffix.lower()
    if suffix == ".htm":
        suffix = ".html"
    if suffix not in FORMATS:
        raise ValueError(
            f"{option}: cannot tell the format of '{path}' from its suffix "
            f"(allowed: {', '.join(FORMATS)})"
        )
    return suffix


def frame_times(
    t_first: float,
    t_last: float,
    fps: float = 30.0,
    speed: float = 1.0,
    start: float | None = None,
    end: float | None = None,
) -> np.ndarray:
    """Simulated times (s) of the frames.

    Frame k shows t = start + k speed / fps, k = 0 .. floor((end - start) fps / speed),
    so the first frame is at ``start`` and the video plays ``speed`` simulated seconds
    per second (1: real time).

    Parameters
    ----------
    t_first, t_last : float
        Range of the stored samples (s).
    fps : float
        Frames per second of the video (1/s), > 0.
    speed : float
        Simulated seconds per second of video, > 0.
    start, end : float, optional
        Simulated interval to show (s); default the whole run.

    Raises
    ------
    ValueError
        For a non-positive fps or speed, or an interval outside the run.
    """
    if not (math.isfinite(fps) and fps > 0.0):
        raise ValueError(f"--fps must be > 0 frames/s, got {fps:g}")
    if not (math.isfinite(speed) and speed > 0.0):
        raise ValueError(f"--speed must be > 0 (1 = real time), got {speed:g}")
    if not t_last > t_first:
        raise ValueError(f"the run holds one sample (t = {t_first:g} s): nothing to animate")
    start = t_first if start is None else float(start)
    end = t_last if end is None else float(end)
    tol = 1e-9 * max(1.0, abs(t_last))
    span = f"the run holds t = {t_first:g} .. {t_last:g} s"
    if not (math.isfinite(start) and t_first - tol <= start < t_last):
        raise ValueError(f"--start must be in [{t_first:g}, {t_last:g}) s ({span}), got {start:g}")
    if not (math.isfinite(end) and start < end <= t_last + tol):
        raise ValueError(f"--end must be in ({start:g}, {t_last:g}] s ({span}), got {end:g}")
    step = speed / fps
    count = math.floor((end - start) / step + 1e-9) + 1
    return np.minimum(start + step * np.arange(count), t_last)


def _drawings(system: AssembledSystem) -> dict[str, tuple]:
    """role -> (part, item, Drawing) of the parts that draw something of their own."""
    out = {}
    for part, item in system.parts:
        drawing = part.draw(item)
        if drawing is not None:
            out[drawing.role] = (part, item, drawing)
    return out


def _marker(vertices: list[tuple[float, float]], up: np.ndarray):
    """A closed marker path with (0, 0) at the anchor, turned so that +y points ``up``."""
    from matplotlib.path import Path as MplPath

    c, s = up[1], -up[0]  # rotation taking (0, 1) to up
    pts = [(c * x - s * y, s * x + c * y) for x, y in vertices]
    return MplPath([*pts, pts[0]], closed=True)


class BeamAnimation:
    """The frames of a result's animation: one figure, its artists updated per frame.

    Parameters
    ----------
    result : SimulationResult
        A result with stored states (a run in memory or from a file, complete or not).
    system : AssembledSystem, optional
        Its system; default rebuilt from the stored scenario.
    fps, speed, start, end
        See :func:`frame_times`.
    scale : float
        Factor on the elastic displacement (u, w) in the drawing, > 0 (1: true
        scale); the factor is printed on the frame. The tip trace is the drawn tip's.
    stations : int
        Points along the drawn beam (>= 2).

    Attributes
    ----------
    times : ndarray
        Simulated time of each frame (s).
    beam : ndarray, shape (frames, stations, 2)
        Drawn neutral axis (m, inertial; the elastic part times ``scale``).
    beam_line : matplotlib.lines.Line2D
        The beam's centre line: after :meth:`draw_frame` (k) its data is ``beam[k]``.
    figure : matplotlib.figure.Figure
        The figure (Agg canvas, ``WIDTH`` x ``HEIGHT`` pixels).
    """

    def __init__(
        self,
        result: SimulationResult,
        system: AssembledSystem | None = None,
        fps: float = 30.0,
        speed: float = 1.0,
        start: float | None = None,
        end: float | None = None,
        scale: float = 1.0,
        stations: int = 41,
    ):
        if not (math.isfinite(scale) and scale > 0.0):
            raise ValueError(f"--scale must be > 0 (1 = true scale), got {scale:g}")
        ds = result.dataset
        t = ds["time"].values
        if t.size == 0:
            raise ValueError("the result holds no samples: nothing to animate")
        self.result = result
        self.system = system if system is not None else stored_system(result)
        self.fps, self.speed, self.scale = float(fps), float(speed), float(scale)
        self.times = frame_times(float(t[0]), float(t[-1]), fps, speed, start, end)
        self._compute(stations)
        self._build_figure()
        self._background = None
        self._moving: list = []

    # -- data -----------------------------------------------------------------------------
    def _compute(self, stations: int) -> None:
        system, times = self.system, self.times
        q, v = states_at(self.result, times)
        xi = np.linspace(0.0, 1.0, stations)
        fields = recovery.beam_fields(system, times, q, xi)
        shape = fields["position"]
        self.beam = (
            shape
            if self.scale == 1.0
            else recovery.beam_fields(system, times, q, xi, self.scale)["position"]
        )
        self.moment = fields["moment"]
        self.deflection = fields["deflection"]
        self.length = np.array([system.length_state(float(s))[0] for s in times])
        self.xi = xi
        beam = system.model.beam
        self.root, self.theta = part_of(beam).root(beam, system, q)
        self.drawings = _drawings(system)
        self.payload: np.ndarray | None = None
        if "payload" in self.drawings:
            part, item, _ = self.drawings["payload"]
            body = part.payload_position(item, system, times, q, v)
            # the payload keeps its true offset from the drawn (scaled) tip
            offset = np.stack([body["x"], body["y"]], axis=-1) - shape[:, -1, :]
            self.payload = self.beam[:, -1, :] + offset
        ds = self.result.dataset
        self.trolley_path = (
            np.stack([ds["trolley_x"].values, ds["trolley_y"].values], axis=-1)
            if "trolley_x" in ds
            else None
        )

    # -- figure ---------------------------------------------------------------------------
    def _limits(self) -> tuple[tuple[float, float], tuple[float, float], float]:
        parts = [self.beam.reshape(-1, 2), self.root]
        if self.payload is not None:
            parts.append(self.payload)
        if self.trolley_path is not None:
            parts.append(self.trolley_path)
        pts = np.concatenate(parts)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        span = float(max(hi[0] - lo[0], hi[1] - lo[1], 1e-3))
        pad = 0.1 * span
        (x0, x1), (y0, y1) = (lo[0] - pad, hi[0] + pad), (lo[1] - pad, hi[1] + pad)
        # widen one range so that a metre is as long in X as in Y on the plane's box
        ratio = (_PLANE[3] * HEIGHT) / (_PLANE[2] * WIDTH)
        if (y1 - y0) < ratio * (x1 - x0):
            grow = 0.5 * (ratio * (x1 - x0) - (y1 - y0))
            y0, y1 = y0 - grow, y1 + grow
        else:
            grow = 0.5 * ((y1 - y0) / ratio - (x1 - x0))
            x0, x1 = x0 - grow, x1 + grow
        return (x0, x1), (y0, y1), span

    def _build_figure(self) -> None:
        from matplotlib import colormaps
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.cm import ScalarMappable
        from matplotlib.collections import LineCollection
        from matplotlib.colors import Normalize
        from matplotlib.figure import Figure
        from matplotlib.patches import Circle

        fig = Figure(figsize=(WIDTH / DPI, HEIGHT / DPI), dpi=DPI)
        FigureCanvasAgg(fig)
        self.figure = fig
        ax = fig.add_axes(_PLANE)
        cax = fig.add_axes((0.86, _PLANE[1], 0.022, _PLANE[3]))
        axw = fig.add_axes((0.09, 0.07, 0.74, 0.17))
        self.axes, self.deflection_axes = ax, axw
        xlim, ylim, span = self._limits()
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.set_autoscale_on(False)
        ax.set_xlabel("X (m)")
        ax.set_ylabel("Y (m)")
        ax.grid(True, alpha=0.3)
        ds = self.result.dataset
        name = ds.attrs.get("scenario_name") or "run"
        rate = "real time" if self.speed == 1.0 else f"{self.speed:g} x real time"
        ax.set_title(f"{name} ({ds.attrs.get('model', 'full')}), {rate}", fontsize=11)

        gravity = np.asarray(self.system.model.gravity, dtype=float)
        g = float(np.hypot(*gravity))
        up = -gravity / g if g > 0.0 else np.array([0.0, 1.0])
        support = self.drawings.get("support")
        kind = support[2].shape if support else "ceiling"
        driven = bool(support and support[2].driven)
        self._hub = None
        self._spoke = None
        x0, y0 = self.root[0]
        if kind == "carriage" and self.trolley_path is not None:
            ax.plot(*self.trolley_path.T, "-", color="0.55", lw=2.5, zorder=1, label="rail")
        if kind == "carriage":
            carriage = _marker([(-1.0, 0.15), (1.0, 0.15), (1.0, 0.9), (-1.0, 0.9)], up)
            (self._support,) = ax.plot(
                [x0], [y0], marker=carriage, ms=26, color="0.35", ls="none", zorder=2
            )
        else:
            ceiling = _marker([(0.0, 0.0), (-0.6, 1.0), (0.6, 1.0)], up)
            (self._support,) = ax.plot(
                [x0], [y0], marker=ceiling, ms=22, color="0.45", ls="none", zorder=2
            )
        if driven:
            radius = 0.035 * span
            self._hub = Circle((x0, y0), radius, fc="0.8", ec="0.2", lw=1.2, zorder=3)
            ax.add_patch(self._hub)
            (self._spoke,) = ax.plot([], [], "-", color="0.2", lw=1.5, zorder=4)
            self._hub_radius = radius
        (self._pin,) = ax.plot([x0], [y0], "o", ms=6, mfc="white", mec="k", zorder=6)

        limit = float(np.max(np.abs(self.moment))) or 1.0
        self._norm = Normalize(-limit, limit)
        cmap = colormaps["coolwarm"]
        self._colored = LineCollection(
            [], cmap=cmap, norm=self._norm, lw=5, zorder=4, capstyle="round"
        )
        ax.add_collection(self._colored)
        fig.colorbar(ScalarMappable(self._norm, cmap), cax=cax, label="bending moment (N m)")
        (self.beam_line,) = ax.plot([], [], "-", color="k", lw=0.8, zorder=5)
        (self.trace,) = ax.plot(
            [], [], "-", color="C2", lw=1.0, alpha=0.8, zorder=3, label="tip trace"
        )
        self._payload = self._rod = None
        payload = self.drawings.get("payload")
        if payload and payload[2].shape == "on_rod":
            (self._rod,) = ax.plot([], [], "-", color="0.25", lw=2.0, zorder=5)
        if self.payload is not None:
            label = payload[2].label
            (self._payload,) = ax.plot(
                [], [], "o", color="C3", ms=11, mec="k", zorder=7, label=label
            )
        ax.legend(loc="lower right", fontsize=8, framealpha=0.7)
        step = self.speed / self.fps
        self._decimals = max(2, min(6, math.ceil(-math.log10(step)) + 1)) if step < 1 else 2
        factor = "true scale" if self.scale == 1.0 else f"x {self.scale:g}"
        self._factor = f"elastic deflection {factor}"
        self._label = ax.text(
            0.02,
            0.97,
            "",
            transform=ax.transAxes,
            va="top",
            ha="left",
            family="monospace",
            fontsize=10,
            zorder=8,
            bbox={"fc": "white", "ec": "0.7", "alpha": 0.8},
        )

        # the deflection inset: w along the beam at true scale
        w_mm = 1e3 * self.deflection
        w_max = float(np.max(np.abs(w_mm))) or 1.0
        axw.set_xlim(0.0, float(self.length.max()))
        axw.set_ylim(-1.15 * w_max, 1.15 * w_max)
        axw.axhline(0.0, color="0.6", lw=0.8)
        (self._w_line,) = axw.plot([], [], "-", color="C0", lw=1.6)
        axw.set_xlabel("material coordinate X along the beam (m)")
        axw.set_ylabel("w (mm)")
        axw.grid(True, alpha=0.3)
        axw.set_title("elastic deflection (body frame, true scale)", fontsize=9, loc="left")

    # -- frames ---------------------------------------------------------------------------
    @property
    def frame_count(self) -> int:
        """Number of frames."""
        return int(self.times.size)

    def draw_frame(self, k: int) -> list:
        """Set every artist to frame ``k``; returns the artists changed."""
        beam = self.beam[k]
        self.beam_line.set_data(beam[:, 0], beam[:, 1])
        self._colored.set_segments(np.stack([beam[:-1], beam[1:]], axis=1))
        self._colored.set_array(0.5 * (self.moment[k, :-1] + self.moment[k, 1:]))
        tips = self.beam[: k + 1, -1, :]
        self.trace.set_data(tips[:, 0], tips[:, 1])
        x0, y0 = self.root[k]
        self._support.set_data([x0], [y0])
        self._pin.set_data([x0], [y0])
        changed = [self.beam_line, self._colored, self.trace, self._support, self._pin]
        if self._hub is not None:
            self._hub.set_center((x0, y0))
            back = self.theta[k] + math.pi
            r = self._hub_radius
            self._spoke.set_data([x0, x0 + r * math.cos(back)], [y0, y0 + r * math.sin(back)])
            changed += [self._hub, self._spoke]
        if self.payload is not None:
            px, py = self.payload[k]
            self._payload.set_data([px], [py])
            changed.append(self._payload)
            if self._rod is not None:
                self._rod.set_data([beam[-1, 0], px], [beam[-1, 1], py])
                changed.append(self._rod)
        d = self._decimals
        self._label.set_text(
            f"t = {self.times[k]:.{d}f} s\nL = {self.length[k]:.4f} m\n{self._factor}"
        )
        self._w_line.set_data(self.xi * self.length[k], 1e3 * self.deflection[k])
        changed += [self._label, self._w_line]
        return changed

    def render(self, k: int) -> np.ndarray:
        """Frame ``k`` as an RGBA image, shape (HEIGHT, WIDTH, 4), uint8 (a view of
        the canvas buffer: copy it to keep it past the next frame).

        Blitting: the static part of the figure (axes, ticks, colour bar, rail) is
        drawn once; each frame restores it and draws only the moving artists.
        """
        changed = self.draw_frame(k)
        canvas = self.figure.canvas
        if self._background is None:
            for artist in changed:
                artist.set_animated(True)
            self._moving = sorted(changed, key=lambda a: a.get_zorder())
            canvas.draw()
            self._background = canvas.copy_from_bbox(self.figure.bbox)
        canvas.restore_region(self._background)
        for artist in self._moving:
            self.figure.draw_artist(artist)
        return np.asarray(canvas.buffer_rgba())

    # -- files ----------------------------------------------------------------------------
    def save(self, path: str | Path, progress: Callable[[float], None] | None = None) -> Path:
        """Write the animation; the format follows the suffix (see :data:`FORMATS`).

        Parameters
        ----------
        path : str or Path
            ``.mp4``, ``.gif`` or ``.html``; written atomically (a temporary file
            renamed into place).
        progress : callable, optional
            Called with the simulated time (s) of each frame rendered.
        """
        path = Path(path)
        fmt = animation_format(path)
        if fmt == ".gif" and self.fps > GIF_MAX_FPS:
            raise ValueError(
                f"--fps: a GIF shows at most {GIF_MAX_FPS:g} frames/s (its delays are whole "
                f"centiseconds), got {self.fps:g}; lower --fps or write MP4"
            )
        writer = {".mp4": self._write_mp4, ".gif": self._write_gif, ".html": self._write_html}
        return atomic_write(path, lambda tmp: writer[fmt](tmp, progress))

    def _frames(self, progress: Callable[[float], None] | None):
        """The RGBA images of every frame, in order (each valid until the next)."""
        for k in range(self.frame_count):
            image = self.render(k)
            if progress is not None:
                progress(float(self.times[k]))
            yield image

    def _write_mp4(self, tmp: Path, progress: Callable[[float], None] | None) -> None:
        import imageio_ffmpeg

        out = imageio_ffmpeg.write_frames(
            str(tmp),
            (WIDTH, HEIGHT),
            pix_fmt_in="rgba",
            fps=self.fps,
            codec="libx264",
            macro_block_size=8,
            ffmpeg_log_level="error",
            output_params=["-f", "mp4"],
        )
        out.send(None)
        try:
            for image in self._frames(progress):
                out.send(image.tobytes())
        finally:
            out.close()

    def _write_gif(self, tmp: Path, progress: Callable[[float], None] | None) -> None:
        from PIL import Image

        # one palette for all frames, from the last one: it holds the colour bar (every
        # colour the beam takes), the whole tip trace and the payload
        def rgb(image: np.ndarray):
            return Image.frombuffer("RGBA", (WIDTH, HEIGHT), image, "raw", "RGBA", 0, 1).convert(
                "RGB"
            )

        last = rgb(self.render(self.frame_count - 1))
        palette = last.quantize(colors=255, method=Image.Quantize.MEDIANCUT)
        frames = [
            rgb(image).quantize(palette=palette, dither=Image.Dither.NONE)
            for image in self._frames(progress)
        ]
        # delays in whole centiseconds whose sum follows the frame times
        ends = np.round(100.0 * np.arange(1, len(frames) + 1) / self.fps)
        durations = (10 * np.diff(np.concatenate([[0.0], ends]))).astype(int)
        frames[0].save(
            tmp,
            format="GIF",
            save_all=True,
            append_images=frames[1:],
            duration=[int(d) for d in durations],
            loop=0,
            optimize=False,
        )

    def _write_html(self, tmp: Path, progress: Callable[[float], None] | None) -> None:
        import html

        import matplotlib
        from matplotlib.animation import FuncAnimation
        from matplotlib.artist import Artist
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        class Screen(Artist):
            """Fills the canvas with a ready RGBA frame of the canvas's size."""

            frame: np.ndarray | None = None

            def draw(self, renderer) -> None:
                if self.frame is not None:
                    np.asarray(renderer.buffer_rgba())[...] = self.frame

        # the player shows a figure whose one artist is the blitted frame: drawing it is
        # a copy, not a redraw of the axes' text (ten times longer)
        screen = Figure(figsize=(WIDTH / DPI, HEIGHT / DPI), dpi=DPI)
        FigureCanvasAgg(screen)
        image = Screen()
        screen.add_artist(image)

        def update(k: int):
            image.frame = self.render(k)
            if progress is not None:
                progress(float(self.times[k]))
            return [image]

        anim = FuncAnimation(
            screen, update, frames=self.frame_count, interval=1000.0 / self.fps, repeat=True
        )
        # every frame embedded whatever its size (the default limit drops frames)
        with matplotlib.rc_context({"animation.embed_limit": 1e6}):
            player = anim.to_jshtml(fps=self.fps, default_mode="loop")
        # the player's one external resource: the web font of its button icons
        player = re.sub(r"<link[^>]*font-awesome[^>]*>", "", player)
        for icon, glyph in _HTML_ICONS.items():
            player = player.replace(f'<i class="{icon}"></i>', glyph)
        ds = self.result.dataset
        title = html.escape(f"varbeam: {ds.attrs.get('scenario_name') or 'run'}")
        tmp.write_text(
            '<!DOCTYPE html>\n<html>\n<head>\n<meta charset="utf-8">\n'
            f"<title>{title}</title>\n</head>\n<body>\n{player}\n</body>\n</html>\n",
            encoding="utf-8",
        )


def animate(
    result: SimulationResult,
    path: str | Path,
    fps: float = 30.0,
    speed: float = 1.0,
    start: float | None = None,
    end: float | None = None,
    scale: float = 1.0,
    progress: Callable[[float], None] | None = None,
    system: AssembledSystem | None = None,
) -> Path:
    """Write the animation of a result to ``path`` (``.mp4``, ``.gif`` or ``.html``).

    Parameters
    ----------
    result : SimulationResult
        A result with stored states (e.g. :func:`varbeam.run.stored.open_result`).
    path : str or Path
        The file; its suffix chooses the format (:data:`FORMATS`).
    fps : float
        Frames per second (1/s).
    speed : float
        Simulated seconds per second of video (1: real time).
    start, end : float, optional
        Simulated interval shown (s); default the whole run.
    scale : float
        Exaggeration of the elastic displacement in the drawing (1: true scale).
    progress : callable, optional
        Called with the simulated time (s) of each frame rendered.
    system : AssembledSystem, optional
        The result's system (default: rebuilt from the stored scenario).

    Returns
    -------
    Path
        ``path``.
    """
    animation_format(path)
    anim = BeamAnimation(result, system, fps=fps, speed=speed, start=start, end=end, scale=scale)
    return anim.save(path, progress)
