"""An animation of one realization's compression (``forcechain animate``, docs/figures.md):
one frame per stored snapshot, nothing interpolated. Left, the force network (contacts
coloured and sized by |F_n| / <|F_n|>, the disks above the threshold F darker, the walls
where they were); right, Z, the wall pressure Pi and whether the contact network spans,
drawn up to the frame's rho as the compression proceeds. Written as MP4 (H.264, through
imageio-ffmpeg, which ships its own ffmpeg) and as a GIF (Pillow), the fallback that
every browser and slide program shows.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.collections import EllipseCollection, LineCollection
from matplotlib.colors import Normalize

from . import style
from .figures import force_scale, network_segments
from .style import COLOR, LABEL, plt

#: frame size in pixels (width, height): multiples of 16, as H.264 encoders want
FRAME = (1280, 640)


@dataclass(frozen=True)
class AnimationResult:
    """What ``animate`` wrote: the files (MP4 absent when imageio-ffmpeg is not
    installed), the frame count, frame size [px], duration [s] and how long it took [s]."""

    mp4: Path | None
    gif: Path | None
    frames: int
    size: tuple[int, int]
    duration: float
    seconds: float


def _frames(realization: dict[str, Any], threshold: float, caption: str) -> list[np.ndarray]:
    """One RGB frame (H, W, 3) uint8 per snapshot of ``realization`` (as read_realization
    returns it)."""
    snaps = realization["snapshots"]
    samples = realization["samples"]
    rho_s = np.asarray(samples["rho"], float)
    Z = np.asarray(samples["Z"], float)
    Pi = np.asarray(samples["Pi"], float)
    spans = np.asarray(samples["percolates"], bool)
    first_walls = np.asarray(snaps[0]["wall_positions"], float)
    lo, hi = first_walls.min(axis=0) - 0.6, first_walls.max(axis=0) + 0.6
    with plt.style.context(style.STYLE):
        fig = plt.figure(figsize=(FRAME[0] / 100, FRAME[1] / 100), dpi=100)
        grid = fig.add_gridspec(2, 2, width_ratios=(1.0, 1.0))
        ax = fig.add_subplot(grid[:, 0])
        axz = fig.add_subplot(grid[0, 1])
        axp = fig.add_subplot(grid[1, 1], sharex=axz)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        disks = EllipseCollection(
            [], [], [], units="xy", offsets=np.zeros((0, 2)), offset_transform=ax.transData
        )
        walls = EllipseCollection(
            [], [], [], units="xy", offsets=np.zeros((0, 2)), offset_transform=ax.transData
        )
        walls.set_facecolor("0.6")
        ax.add_collection(disks)
        ax.add_collection(walls)
        norm = Normalize(0, 2.5)
        lines = LineCollection([], cmap=style.FORCE_CMAP, norm=norm, capstyle="round")
        ax.add_collection(lines)
        fig.colorbar(lines, ax=ax, shrink=0.7, pad=0.01, label=LABEL["fn_rel"])
        title = ax.set_title("")
        z_line = axz.plot([], [], color=COLOR["Z"])[0]
        z_dot = axz.plot([], [], "o", color=COLOR["Z"])[0]
        p_line = axp.plot([], [], color=COLOR["Pi"])[0]
        p_dot = axp.plot([], [], "o", color=COLOR["Pi"])[0]
        span_band = axz.fill_between(rho_s, 0, 0, color=COLOR["rho_p"], alpha=0.2, lw=0)
        for a in (axz, axp):
            a.set_xlim(rho_s[0], rho_s[-1])
            a.grid(True, alpha=0.3)
        axz.set_ylim(0, max(1.0, float(np.nanmax(Z)) * 1.05))
        # log axis: Pi rises by orders of magnitude through jamming; the samples below
        # a millionth of its largest value (before contacts) sit on the floor
        top = float(np.nanmax(Pi)) if np.isfinite(Pi).any() and np.nanmax(Pi) > 0 else 1.0
        floor = top * 1e-6
        Pi = np.where(np.isfinite(Pi), np.maximum(Pi, floor), floor)
        axp.set_yscale("log")
        axp.set_ylim(floor, top * 2)
        axz.set_ylabel(LABEL["Z"])
        axp.set_ylabel(LABEL["Pi"])
        axp.set_xlabel(LABEL["rho"])
        axz.tick_params(labelbottom=False)
        status = axz.text(0.02, 0.92, "", transform=axz.transAxes, va="top", fontsize=9)
        fig.supxlabel(caption, fontsize=7, color="0.3")
        frames = []
        for snap in snaps:
            pos = np.asarray(snap["positions"], float)
            d = np.asarray(snap["diameters"], float)
            f = np.asarray(snap["f"], float)
            rel = f / f.mean() if f.mean() > 0 else np.zeros_like(f)
            disks.set_offsets(pos)
            disks.set_widths(d)
            disks.set_heights(d)
            disks.set_angles(np.zeros(len(d)))
            disks.set_facecolor(np.where((rel > threshold)[:, None], [[0.72] * 3], [[0.92] * 3]))
            w = np.asarray(snap["wall_positions"], float)
            walls.set_offsets(w)
            walls.set_widths(np.ones(len(w)))
            walls.set_heights(np.ones(len(w)))
            walls.set_angles(np.zeros(len(w)))
            net = network_segments(snap)
            scale = force_scale(net)
            lines.set_segments(list(net["segments"]))
            lines.set_array(net["force"] / scale)
            lines.set_linewidths(np.minimum(0.3 + 1.0 * net["force"] / scale, 3.5))
            k = int(np.argmin(np.abs(rho_s - snap["rho"])))
            upto = slice(0, k + 1)
            z_line.set_data(rho_s[upto], Z[upto])
            z_dot.set_data([rho_s[k]], [Z[k]])
            p_line.set_data(rho_s[upto], Pi[upto])
            p_dot.set_data([rho_s[k]], [Pi[k]])
            span_band.remove()
            span_band = axz.fill_between(
                rho_s[upto],
                0,
                axz.get_ylim()[1],
                where=spans[upto],
                color=COLOR["rho_p"],
                alpha=0.15,
                lw=0,
            )
            perc = "spans" if spans[k] else "does not span"
            status.set_text(
                rf"$\rho = {rho_s[k]:.3f}$,  $Z = {Z[k]:.2f}$,  "
                rf"$\Pi = {style.sci(float(samples['Pi'][k]))}\,mg/d$"
                f"\ncontact network {perc} (shaded: spanning)"
            )
            status.set_color(COLOR["rho_p"] if spans[k] else "0.2")
            title.set_text(
                rf"$\rho = {snap['rho']:.3f}$: contacts by force; darker disks "
                rf"$f_i > {threshold:g}\,\langle f\rangle$"
            )
            fig.canvas.draw()
            if not frames:  # lay out once: the frames do not jump as their texts change
                fig.set_layout_engine("none")
            frames.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
        plt.close(fig)
    return frames


def animate(
    realization: dict[str, Any],
    out: Path,
    fps: float = 8.0,
    threshold: float = 1.0,
    gif: bool = True,
    mp4: bool = True,
    caption: str = "",
) -> AnimationResult:
    """Write ``out.mp4`` and ``out.gif`` (``out`` without a suffix) of ``realization``'s
    snapshots at ``fps`` frames per second; ``threshold`` F [<f>] darkens the disks with
    ``f_i > F <f>``. An MP4 needs imageio-ffmpeg; without it only the GIF is written."""
    import imageio.v2 as imageio

    t0 = time.perf_counter()
    if not realization["snapshots"]:
        raise ValueError("the realization has no snapshots")
    frames = _frames(realization, threshold, caption)
    mp4_path = gif_path = None
    if mp4:
        try:
            import imageio_ffmpeg  # noqa: F401  (the ffmpeg binary imageio writes MP4 with)
        except ImportError:
            mp4 = False
    if mp4:
        mp4_path = out.parent / f"{out.name}.mp4"
        imageio.mimwrite(mp4_path, frames, fps=fps, codec="libx264", quality=8, macro_block_size=16)
    if gif or mp4_path is None:
        gif_path = out.parent / f"{out.name}.gif"
        # the GIF at half size: a quarter of the bytes, still legible
        from PIL import Image

        small = [
            Image.fromarray(f).resize((FRAME[0] // 2, FRAME[1] // 2), Image.Resampling.LANCZOS)
            for f in frames
        ]
        small[0].save(
            gif_path,
            save_all=True,
            append_images=small[1:],
            duration=round(1000 / fps),
            loop=0,
            optimize=True,
        )
    h, w = frames[0].shape[:2]
    return AnimationResult(
        mp4=mp4_path,
        gif=gif_path,
        frames=len(frames),
        size=(w, h),
        duration=len(frames) / fps,
        seconds=time.perf_counter() - t0,
    )
