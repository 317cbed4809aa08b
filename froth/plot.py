"""Pictures: the foam (periodic-aware, films coloured by tension) and rheology curves.

Every function draws on a matplotlib ``Figure`` made here (or on an ``ax`` the caller gives),
never through pyplot's global state, so it works headless and does not disturb a notebook.
Each writes a picture when given ``path`` (the format from its extension: .png, .pdf, .svg, ...;
others are refused; written atomically through ``froth.fileio``) and returns the Figure.
"""

from __future__ import annotations

import os

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

from froth import fileio
from froth.errors import FrothError
from froth.mesh.foam import Foam

DPI = 100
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
        import shutil

        import matplotlib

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
):
    """Draw the foam: films coloured by tension with a colorbar, box outline, equal aspect.

    tension: (S,) segment tensions (default ``froth.mesh.geometry.seg_tensions(foam, 0.0)``, the
    films' gamma_eq). Periodic-aware through ``foam_lines``; one LineCollection, so ~10^4
    segments draw in well under a second. Returns the Figure (PNG written to ``path`` if given).
    """
    from froth.mesh.geometry import seg_tensions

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
    vmin, vmax = (float(finite.min()), float(finite.max())) if len(finite) else (0.0, 1.0)
    if vmax - vmin < 1e-9 * max(1.0, abs(vmax)):  # uniform tension: a readable unit band
        vmin, vmax = vmin - 0.05 * max(1.0, abs(vmin)), vmax + 0.05 * max(1.0, abs(vmax))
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
    from froth.analysis import herschel_bulkley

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
