"""Pictures: the foam (periodic-aware, films coloured by tension) and rheology curves.

Every function draws on a matplotlib ``Figure`` made here (or on an ``ax`` the caller gives),
never through pyplot's global state, so it works headless and does not disturb a notebook.
Each writes a picture when given ``path`` (the format from its extension: .png, .pdf, .svg, ...;
others are refused; written atomically through ``froth.fileio``) and returns the Figure.
``movie`` renders a trajectory (froth.trajectory) frame by frame with the same film colouring
to a .gif (Pillow) or .mp4 (ffmpeg: on PATH, or imageio-ffmpeg's); ``foam_png`` is the small
picture a Foam shows in Jupyter, ``trajectory_html`` the HTML/JS animation a Trajectory shows
there.
"""

from __future__ import annotations

import io
import os
import shutil

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

from froth import fileio
from froth.analysis import herschel_bulkley
from froth.errors import FrothError
from froth.mesh.foam import Foam
from froth.mesh.geometry import seg_tensions

DPI = 100
MOVIE_FORMATS = ("gif", "mp4")
MAX_GIF_FRAMES = 300  # a GIF is assembled in memory (~0.25 MB a frame): longer runs are thinned
MAX_MP4_FRAMES = 100_000  # ffmpeg takes frames as they are drawn (memory stays one frame)
GIF_DPI = 80
# a clipped piece shorter than this fraction of its segment is a touch of a box corner/edge
PIECE_MIN = 1e-12


# ------------------------------------------------------------------ helpers
def _figure(ax, figsize=(6.0, 4.5)):
    """(fig, ax): the caller's axes, or a new Agg-backed Figure with one axes."""
    if ax is not None:
        return ax.figure, ax
    fig = Figure(figsize=figsize, dpi=DPI)
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot(1, 1, 1)


def image_format(path) -> str:
    """The image format of ``path`` from its extension (``png``, ``pdf``, ``svg``, ...), or a
    FrothError naming the formats matplotlib can write."""
    name = os.fspath(path)
    ext = os.path.splitext(name)[1].lower().lstrip(".")
    supported = FigureCanvasAgg.get_supported_filetypes()
    if ext not in supported:
        why = f"'.{ext}' is not an image format" if ext else "the name has no image extension"
        raise FrothError(
            f"cannot write a picture to {name}: {why}",
            hint="use one of " + ", ".join("." + k for k in sorted(supported)),
        )
    if ext == "pgf":  # matplotlib's PGF writer runs TeX to measure the text
        import matplotlib  # the heavy optional dependency

        tex = str(matplotlib.rcParams.get("pgf.texsystem", "xelatex"))
        if shutil.which(tex) is None:
            raise FrothError(
                f"cannot write a picture to {name}: .pgf needs {tex}, which is not installed",
                hint="use .pdf or .svg",
            )
    return ext


def _save(fig: Figure, path) -> Figure:
    """Write the figure to ``path`` in the format of its extension, atomically."""
    if path is not None:
        fmt = image_format(path)
        with fileio.atomic_open(path, binary=True) as fh:
            try:
                fig.savefig(fh, dpi=DPI, format=fmt)
            except (RuntimeError, ValueError) as err:  # a writer missing a tool or a library
                raise FrothError(f"cannot write a picture to {os.fspath(path)}: {err}") from None
    return fig


def _curves(x, ys) -> list[tuple[np.ndarray, np.ndarray]]:
    """Normalise (x, y) or ([x...], [y...]) or (x, [y...]) to a list of (x, y) array pairs."""
    if ys is None:
        return []
    many = isinstance(ys, (list, tuple)) and len(ys) > 0 and np.ndim(ys[0]) >= 1
    ys = list(ys) if many else [ys]
    xs_many = isinstance(x, (list, tuple)) and len(x) > 0 and np.ndim(x[0]) >= 1
    xs = list(x) if xs_many else [x] * len(ys)
    if len(xs) != len(ys):
        raise FrothError(f"{len(xs)} x series for {len(ys)} y series")
    out = []
    for i, (a, b) in enumerate(zip(xs, ys, strict=True)):
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        if a.shape != b.shape or a.ndim != 1:
            raise FrothError(f"curve {i}: x has shape {a.shape} but y has shape {b.shape}")
        out.append((a, b))
    return out


def _labels(labels, n: int) -> list[str | None]:
    if labels is None:
        return [None] * n
    if isinstance(labels, str):
        labels = [labels]
    labels = list(labels)
    if len(labels) != n:
        raise FrothError(f"{len(labels)} labels for {n} curves")
    return labels


# ------------------------------------------------------------------ the foam
def foam_lines(foam: Foam, return_index: bool = False):
    """(K, 2, 2) line pieces that draw every segment where it is, inside the box.

    On a torus each segment runs from pos[a] to pos[a] + d (d the wrapped segment vector);
    where it leaves the box (the parallelogram spanned by the rows of ``periods`` from the
    origin) it is cut, and the parts outside are shifted back in by lattice vectors, so no
    line crosses the box and every piece lies in it. The clip is done in lattice coordinates
    u = x @ inv(periods), where the box is the unit square. A plane foam gives one piece per
    segment. With ``return_index`` also returns the (K,) segment index of every piece.
    """
    start = foam.pos[foam.seg_a]
    if foam.periods is None:
        lines = np.stack([start, foam.pos[foam.seg_b]], axis=1)
        idx = np.arange(foam.n_segments)
        return (lines, idx) if return_index else lines
    d = foam.seg_vectors()
    P = np.asarray(foam.periods, dtype=float)
    inv = np.linalg.inv(P)
    u0 = start @ inv
    u0 = u0 - np.floor(u0)
    du = d @ inv
    u1 = u0 + du
    lo = np.floor(np.minimum(u0, u1).min(axis=0)).astype(int) if len(u0) else np.zeros(2, int)
    hi = np.floor(np.maximum(u0, u1).max(axis=0)).astype(int) if len(u0) else np.zeros(2, int)
    pieces, owners = [], []
    with np.errstate(divide="ignore", invalid="ignore"):
        for i in range(lo[0], hi[0] + 1):
            for j in range(lo[1], hi[1] + 1):
                q0 = u0 - np.array([i, j], dtype=float)
                # Liang-Barsky: the parameter range of q0 + s du inside [0, 1]^2
                s_in = np.zeros(len(q0))
                s_out = np.ones(len(q0))
                ok = np.ones(len(q0), dtype=bool)
                for k in range(2):
                    flat = du[:, k] == 0
                    ok &= ~flat | ((q0[:, k] >= 0) & (q0[:, k] <= 1))
                    a = (0.0 - q0[:, k]) / du[:, k]
                    b = (1.0 - q0[:, k]) / du[:, k]
                    s_in = np.where(flat, s_in, np.maximum(s_in, np.minimum(a, b)))
                    s_out = np.where(flat, s_out, np.minimum(s_out, np.maximum(a, b)))
                keep = ok & (s_out - s_in > PIECE_MIN)
                if not keep.any():
                    continue
                q, dq = q0[keep], du[keep]
                ends = np.stack(
                    [q + s_in[keep, None] * dq, q + s_out[keep, None] * dq], axis=1
                )  # (k, 2, 2) lattice coordinates
                pieces.append(np.clip(ends, 0.0, 1.0) @ P)
                owners.append(np.nonzero(keep)[0])
    if pieces:
        lines = np.concatenate(pieces)
        idx = np.concatenate(owners)
        order = np.argsort(idx, kind="stable")
        lines, idx = lines[order], idx[order]
    else:
        lines, idx = np.zeros((0, 2, 2)), np.zeros(0, dtype=int)
    return (lines, idx) if return_index else lines


def plot_foam(
    foam: Foam,
    path=None,
    tension=None,
    ax=None,
    title=None,
    cmap="viridis",
    linewidth=1.0,
    clim=None,
):
    """Draw the foam: films coloured by tension with a colorbar, box outline, equal aspect.

    tension: (S,) segment tensions (default ``froth.mesh.geometry.seg_tensions(foam, 0.0)``, the
    films' gamma_eq). Periodic-aware through ``foam_lines``; one LineCollection, so ~10^4
    segments draw in well under a second. Returns the Figure (PNG written to ``path`` if given).
    """
    if tension is None:
        tension = seg_tensions(foam, 0.0)
    tension = np.asarray(tension, dtype=float)
    if tension.shape != (foam.n_segments,):
        raise FrothError(
            f"tension has shape {tension.shape}; one value per segment, "
            f"({foam.n_segments},), is needed"
        )
    lines, idx = foam_lines(foam, return_index=True)
    fig, ax = _figure(ax, figsize=(6.5, 5.5))
    vals = tension[idx]
    finite = vals[np.isfinite(vals)]
    vmin, vmax = _clim(finite) if clim is None else clim
    lc = LineCollection(lines, array=vals, cmap=cmap, linewidths=linewidth)
    lc.set_clim(vmin, vmax)
    ax.add_collection(lc)
    fig.colorbar(lc, ax=ax, label="film tension γ / γ_eq")
    if foam.periods is not None:
        P = np.asarray(foam.periods, dtype=float)
        box = np.array([[0.0, 0.0], P[0], P[0] + P[1], P[1], [0.0, 0.0]])
        ax.plot(box[:, 0], box[:, 1], color="0.4", lw=0.8, ls="--")
        pts = box
    else:
        pts = lines.reshape(-1, 2) if len(lines) else np.zeros((1, 2))
    span = np.ptp(pts, axis=0).max() if len(pts) else 1.0
    pad = 0.02 * (span if span > 0 else 1.0)
    ax.set_xlim(pts[:, 0].min() - pad, pts[:, 0].max() + pad)
    ax.set_ylim(pts[:, 1].min() - pad, pts[:, 1].max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    if title is None:
        title = (
            f"{foam.n_bubbles} bubbles, {foam.n_films} films, {foam.n_segments} segments; "
            f"t = {foam.time:.4g}, ε = {foam.strain:.4g}"
        )
    ax.set_title(title, fontsize=9)
    return _save(fig, path)


def _clim(finite: np.ndarray) -> tuple[float, float]:
    """The colour range of tensions: min to max, or a readable band around a uniform one."""
    vmin, vmax = (float(finite.min()), float(finite.max())) if len(finite) else (0.0, 1.0)
    if vmax - vmin < 1e-9 * max(1.0, abs(vmax)):  # uniform tension: a readable unit band
        vmin, vmax = vmin - 0.05 * max(1.0, abs(vmin)), vmax + 0.05 * max(1.0, abs(vmax))
    return vmin, vmax


def foam_png(foam: Foam, size=(4.2, 3.6), dpi=72, tension=None) -> bytes:
    """A small PNG of the foam as ``plot_foam`` draws it (films at their gamma_eq, or at
    ``tension``): what ``Foam._repr_png_`` (and a Session's) shows in Jupyter."""
    fig = Figure(figsize=size, dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    plot_foam(
        foam,
        ax=ax,
        tension=tension,
        title=f"{foam.n_bubbles} bubbles; t = {foam.time:.4g}, ε = {foam.strain:.4g}",
    )
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


# ------------------------------------------------------------------ movies
def movie_format(path) -> str:
    """``gif`` or ``mp4`` from the extension of ``path``; a FrothError otherwise, and for
    .mp4 when ffmpeg is not installed (naming .gif, which needs only Pillow)."""
    name = os.fspath(path)
    ext = os.path.splitext(name)[1].lower().lstrip(".")
    if ext not in MOVIE_FORMATS:
        why = f"'.{ext}' is not a movie format" if ext else "the name has no extension"
        raise FrothError(f"cannot write a movie to {name}: {why}", hint="use .gif or .mp4")
    if ext == "mp4" and _ffmpeg() is None:
        raise FrothError(
            f"cannot write {name}: an .mp4 movie needs ffmpeg, which is not installed "
            "(not on PATH, and the imageio-ffmpeg package is not installed)",
            hint='pip install "froth[movie]" brings an ffmpeg; or write a GIF (needs no '
            f'ffmpeg): movie "{os.path.splitext(name)[0]}.gif"',
        )
    return ext


def _ffmpeg() -> str | None:
    """The ffmpeg binary an MP4 is written with: matplotlib's ``animation.ffmpeg_path``
    (default "ffmpeg") or ``ffmpeg`` found on PATH, else the one the imageio-ffmpeg package
    ships (the ``movie`` extra); None when there is none."""
    import matplotlib  # the heavy optional dependency: only a movie asks where ffmpeg is

    configured = str(matplotlib.rcParams.get("animation.ffmpeg_path", "ffmpeg"))
    found = shutil.which(configured) or shutil.which("ffmpeg")
    if found:
        return found
    try:
        import imageio_ffmpeg  # optional: froth[movie]
    except ImportError:
        return None
    try:
        exe = imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:  # the package without a binary for this platform
        return None
    return exe if exe and os.access(exe, os.X_OK) else None


def _movie_frames(n: int, cap: int) -> np.ndarray:
    """Indices of at most ``cap`` frames of ``n``, evenly spread, first and last kept."""
    if n <= cap:
        return np.arange(n)
    return np.unique(np.round(np.linspace(0, n - 1, cap)).astype(int))


def movie(traj, path, fps=None, cmap="viridis", linewidth=1.0, between=None) -> int:
    """Render a trajectory to ``path`` (.gif or .mp4); returns the number of frames drawn.

    ``traj`` is a froth.trajectory.Trajectory (anything with ``len``, ``foam(i)``,
    ``tension(i)``). Films are coloured by their recorded tension as ``plot_foam`` colours
    them, on one colour scale and one view for the whole movie (the range over the frames
    drawn), so colours and the box compare across frames. A GIF holds at most
    MAX_GIF_FRAMES frames (evenly chosen from a longer trajectory), an MP4 MAX_MP4_FRAMES.
    The file is written atomically. ``fps`` default: 10 frames a second. ``between``, if
    given, is called before each frame is drawn (a caller's stop check: it may raise, and
    nothing is written then), so a stop never lands inside matplotlib's own code."""
    fmt = movie_format(path)
    n = len(traj)
    if n == 0:
        raise FrothError(f"cannot write {os.fspath(path)}: the trajectory has no frames")
    fps = 10.0 if fps is None else float(fps)
    if not (np.isfinite(fps) and 0 < fps <= 1000):
        raise FrothError(f"movie fps must be in (0, 1000], not {fps}")
    chosen = _movie_frames(n, MAX_GIF_FRAMES if fmt == "gif" else MAX_MP4_FRAMES)
    dpi = GIF_DPI if fmt == "gif" else DPI
    fig = Figure(figsize=(6.5, 5.5), dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax, lc, box_line, title = _frames_axes(fig, traj, chosen, cmap, linewidth)
    ax.set_xlabel("x")
    ax.set_ylabel("y")

    def draw(i: int) -> None:
        if between is not None:
            between()
        _draw_frame(traj, i, n, lc, box_line, title)
        canvas.draw()

    if fmt == "gif":
        from PIL import Image  # Pillow comes with matplotlib; only a GIF needs it

        images = []
        for i in chosen:
            draw(int(i))
            rgb = np.asarray(canvas.buffer_rgba())[..., :3]
            images.append(Image.fromarray(rgb).quantize(colors=255))
        with fileio.atomic_open(path, binary=True) as fh:
            images[0].save(
                fh,
                format="GIF",
                save_all=True,
                append_images=images[1:],
                duration=max(20, int(round(1000.0 / fps))),
                loop=0,
            )
        return len(images)
    import matplotlib  # (loaded already by the Figure above)
    from matplotlib.animation import FFMpegWriter  # ffmpeg's pipe; only an .mp4 needs it

    exe = _ffmpeg() or "ffmpeg"
    with fileio.atomic_path(path) as tmp, matplotlib.rc_context({"animation.ffmpeg_path": exe}):
        writer = FFMpegWriter(fps=fps)
        try:
            with writer.saving(fig, tmp, dpi):
                for i in chosen:
                    draw(int(i))
                    writer.grab_frame()
        except (OSError, RuntimeError, ValueError) as err:
            raise FrothError(f"cannot write {os.fspath(path)}: ffmpeg failed: {err}") from None
    return len(chosen)


MAX_HTML_FRAMES = 60  # an HTML animation embeds every frame as a PNG (~30 kB each at 72 dpi)
HTML_DPI = 72


def _draw_frame(traj, i: int, n: int, lc, box_line, title) -> None:
    """Frame i of n of an animation into its artists: the films coloured by tension, the box
    and the title (``movie`` and ``trajectory_html`` draw every frame so)."""
    foam, tension = traj.foam(i), traj.tension(i)
    lines, idx = foam_lines(foam, return_index=True)
    lc.set_segments(lines)
    lc.set_array(np.asarray(tension, dtype=float)[idx])
    if foam.periods is not None:
        P = np.asarray(foam.periods, dtype=float)
        box = np.array([[0.0, 0.0], P[0], P[0] + P[1], P[1], [0.0, 0.0]])
        box_line.set_data(box[:, 0], box[:, 1])
    title.set_text(
        f"{foam.n_bubbles} bubbles; t = {foam.time:.4g}, ε = {foam.strain:.4g} "
        f"(frame {i + 1} of {n})"
    )


def _frames_view(traj, chosen):
    """One pass over the chosen frames (one in memory at a time) for what every frame of an
    animation shares: the tension colour range, the corners of the view and its padding
    ((2,) clim, (k, 2) points, pad), as ``movie`` and ``trajectory_html`` draw them."""
    lo, hi = np.inf, -np.inf
    corners = []
    for i in chosen:
        foam, tension = traj.foam(int(i)), traj.tension(int(i))
        finite = tension[np.isfinite(tension)]
        if len(finite):
            lo, hi = min(lo, float(finite.min())), max(hi, float(finite.max()))
        if foam.periods is not None:
            P = np.asarray(foam.periods, dtype=float)
            corners.append(np.array([[0.0, 0.0], P[0], P[0] + P[1], P[1]]))
        elif foam.n_points:
            corners.append(np.array([foam.pos.min(axis=0), foam.pos.max(axis=0)]))
    clim = _clim(np.array([lo, hi]) if np.isfinite(lo) else np.zeros(0))
    pts = np.concatenate(corners) if corners else np.zeros((1, 2))
    return clim, pts, 0.02 * (float(np.ptp(pts, axis=0).max()) or 1.0)


def _frames_axes(fig, traj, chosen, cmap, linewidth):
    """The axes ``movie`` and ``trajectory_html`` draw frames on: one view and one colour
    scale for the chosen frames (``_frames_view``), the films' (empty) line collection, the
    box's dashed line and the title; returns (ax, lines, box_line, title)."""
    clim, pts, pad = _frames_view(traj, chosen)
    ax = fig.add_subplot(1, 1, 1)
    lc = LineCollection(np.zeros((0, 2, 2)), cmap=cmap, linewidths=linewidth)
    lc.set_clim(*clim)
    lc.set_array(np.zeros(0))
    ax.add_collection(lc)
    fig.colorbar(lc, ax=ax, label="film tension γ / γ_eq")
    (box_line,) = ax.plot([], [], color="0.4", lw=0.8, ls="--")
    ax.set_xlim(pts[:, 0].min() - pad, pts[:, 0].max() + pad)
    ax.set_ylim(pts[:, 1].min() - pad, pts[:, 1].max() + pad)
    ax.set_aspect("equal")
    return ax, lc, box_line, ax.set_title("", fontsize=9)


def trajectory_html(traj, frames: int = MAX_HTML_FRAMES, fps: float = 10.0) -> str:
    """A trajectory as an HTML/JavaScript animation (matplotlib's ``Animation.to_jshtml``:
    the frames embedded as PNGs with a player; no ffmpeg): what a ``Trajectory`` shows in
    Jupyter (``_repr_html_``). At most ``frames`` frames, evenly chosen, first and last
    kept; drawn as ``movie`` draws them (films coloured by tension on one scale for the
    whole animation, one view, the box dashed)."""
    from matplotlib.animation import FuncAnimation

    n = len(traj)
    if n == 0:
        return f"<p>{traj!r}: no frames</p>"
    chosen = _movie_frames(n, max(1, int(frames)))
    fig = Figure(figsize=(5.0, 4.2), dpi=HTML_DPI)
    FigureCanvasAgg(fig)
    ax, lc, box_line, title = _frames_axes(fig, traj, chosen, "viridis", 1.0)

    def draw(k: int):
        _draw_frame(traj, int(chosen[k]), n, lc, box_line, title)
        return (lc, box_line, title)

    anim = FuncAnimation(fig, draw, frames=len(chosen), interval=1000.0 / float(fps), blit=False)
    return anim.to_jshtml(fps=float(fps), default_mode="loop")


# ------------------------------------------------------------------ rheology curves
def plot_stress_strain(
    strain, sxy, sxy_uniform=None, path=None, labels=None, ax=None, title=None, ylabel=None
):
    """σ_xy against strain: solid with the actual tensions, dashed with uniform tension γ_av
    (as the paper's Figs. 4-5). strain, sxy, sxy_uniform: (N,) arrays, or lists of them for
    several curves (strain may be one array shared by all); labels: one per curve.
    ``plot_stress_strain(strain, sxy, "file.png")`` (a path in third place) also works."""
    if isinstance(sxy_uniform, (str, os.PathLike)) and path is None:
        path, sxy_uniform = sxy_uniform, None
    curves = _curves(strain, sxy)
    uniform = _curves(strain, sxy_uniform)
    if uniform and len(uniform) != len(curves):
        raise FrothError(f"{len(uniform)} uniform-tension curves for {len(curves)} curves")
    names = _labels(labels, len(curves))
    fig, ax = _figure(ax)
    for k, (x, y) in enumerate(curves):
        (line,) = ax.plot(x, y, "-", lw=1.2, label=names[k])
        if uniform:
            ux, uy = uniform[k]
            ax.plot(ux, uy, "--", lw=1.0, color=line.get_color())
    ax.set_xlabel("strain ε")
    ax.set_ylabel(ylabel or "σ_xy / (γ_eq / √A_av)")
    if uniform:
        ax.plot([], [], "k-", lw=1.2, label="actual tensions")
        ax.plot([], [], "k--", lw=1.0, label="uniform tension γ_av")
    if any(n is not None for n in names) or uniform:
        ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_lissajous(strain, stress, path=None, labels=None, ax=None, title=None):
    """Stress against strain over one cycle (or several curves), e.g. from
    ``froth.analysis.lissajous``: an ellipse for a viscoelastic response, a parallelogram
    above yield (the paper's Figs. 8 and 10b). (N,) arrays or lists of them."""
    curves = _curves(strain, stress)
    names = _labels(labels, len(curves))
    fig, ax = _figure(ax)
    for k, (x, y) in enumerate(curves):
        ax.plot(x, y, "-", lw=1.2, label=names[k])
    ax.axhline(0, color="0.7", lw=0.6)
    ax.axvline(0, color="0.7", lw=0.6)
    ax.set_xlabel("strain ε")
    ax.set_ylabel("σ_xy / (γ_eq / √A_av)")
    if any(n is not None for n in names):
        ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return _save(fig, path)


def plot_flow_curve(rates, sigma_y, sigma_err=None, fit=None, path=None, ax=None, title=None):
    """Flow curve: plateau stress σ_Y against shear rate with error bars (the paper's Fig. 7).

    rates, sigma_y, sigma_err: (N,) arrays. fit: a ``froth.analysis.herschel_bulkley`` dict
    to draw σ0 + K rate^n, or True to fit here (weighted by sigma_err)."""
    r = np.asarray(rates, dtype=float)
    s = np.asarray(sigma_y, dtype=float)
    e = None if sigma_err is None else np.asarray(sigma_err, dtype=float)
    if r.shape != s.shape or (e is not None and e.shape != r.shape):
        raise FrothError("rates, sigma_y and sigma_err must have the same length")
    if fit is True:
        fit = herschel_bulkley(r, s, e)
    fig, ax = _figure(ax)
    ax.errorbar(r, s, yerr=e, fmt="o", ms=4, capsize=3, label="simulation")
    if fit:
        grid = np.linspace(0.0, float(r.max()) * 1.05, 300)
        ax.plot(
            grid,
            fit["sigma0"] + fit["K"] * grid ** fit["n"],
            "-",
            label=(f"σ0 + K ε̇^n: σ0 = {fit['sigma0']:.3g}, K = {fit['K']:.3g}, n = {fit['n']:.3g}"),
        )
    ax.set_xlabel("shear rate ε̇")
    ax.set_ylabel("σ_Y / (γ_eq / √A_av)")
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    ax.grid(alpha=0.3)
    return _save(fig, path)


def plot_moduli(x, G1, G2, path=None, xlabel="ω", logx=True, logy=True, ax=None, title=None):
    """Storage G' (filled) and loss G'' (open) moduli against x (ω or ε0; the paper's Figs. 9
    and 11). x, G1, G2: (N,) arrays."""
    x, G1, G2 = (np.asarray(v, dtype=float) for v in (x, G1, G2))
    if not (x.shape == G1.shape == G2.shape):
        raise FrothError(f"x, G1, G2 have shapes {x.shape}, {G1.shape}, {G2.shape}")
    fig, ax = _figure(ax)
    ax.plot(x, G1, "o-", label="G′ (storage)")
    ax.plot(x, G2, "s--", mfc="none", label="G″ (loss)")
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("modulus / (γ_eq / √A_av)")
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    ax.grid(alpha=0.3, which="both")
    return _save(fig, path)
