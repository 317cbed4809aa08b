"""froth: a scripted geometry kernel for two-dimensional dry foams (Viscous Froth with surfactant).

The command language is a thin layer over this API::

    import froth
    foam = froth.voronoi(100, seed=1, area=0.03)      # a Foam (struct-of-arrays, numpy)
    s = froth.run("voronoi 20 seed 1\\nrelax 0.1\\nstress")   # a Session
    s.results[-1]["sxy"], s.foam.pos, s.series["sxy"]
    traj = froth.load_trajectory("run.traj")          # frames of `record positions`, lazily
"""

from __future__ import annotations

from froth import _numba_cache

# first: froth's numba kernels, decorated with their cache in a folder keyed by their sources
with _numba_cache.keyed():
    from froth import laws  # noqa: F401
    from froth.kernel import minimize, rkc, step, topology  # noqa: F401
    from froth.mesh import primitives  # noqa: F401
from froth.errors import FrothError, FrothInterrupted
from froth.interp.session import Session
from froth.lang import datafile as _datafile
from froth.mesh import generate as _generate
from froth.mesh.build import build_foam
from froth.mesh.foam import Foam
from froth.settings import Settings
from froth.trajectory import Trajectory, load_trajectory

__version__ = "0.1.0"
__all__ = [
    "Foam",
    "FrothError",
    "FrothInterrupted",
    "Session",
    "Settings",
    "Trajectory",
    "build_foam",
    "honeycomb",
    "load",
    "load_trajectory",
    "run",
    "voronoi",
    "__version__",
]


def _foam_png(foam: Foam) -> bytes:
    """The picture a Foam shows in Jupyter (froth.plot.foam_png)."""
    from froth.plot import foam_png  # matplotlib is heavy: loaded when a picture is asked for

    return foam_png(foam)


# The mesh layer draws nothing (it may not import froth.plot): the package gives Foam its
# Jupyter picture here, where every layer is in reach.
Foam._repr_png_ = _foam_png


def _trajectory_html(traj: Trajectory) -> str:
    """The animation a Trajectory shows in Jupyter (froth.plot.trajectory_html)."""
    from froth.plot import trajectory_html  # matplotlib: loaded when the animation is asked for

    return trajectory_html(traj)


# (froth.trajectory and froth.plot are siblings, which may not import each other)
Trajectory._repr_html_ = _trajectory_html


def load(path) -> Foam:
    """The foam of a ``.froth`` or Surface Evolver ``.fe`` datafile."""
    return _datafile.load(path).foam


def voronoi(n: int, seed: int = 0, area=None, lloyd: int = 0, mu2=None) -> Foam:
    """A periodic Voronoi foam of n bubbles (``froth.mesh.generate.voronoi`` also gives its report)."""
    return _generate.voronoi(n, seed=seed, area=area, lloyd=lloyd, mu2=mu2)[0]


def honeycomb(nx: int, ny: int, area=None, angle: float = 0.0) -> Foam:
    """A periodic honeycomb of nx x ny hexagons (``froth.mesh.generate.honeycomb`` gives the report)."""
    return _generate.honeycomb(nx, ny, area=area, angle=angle)[0]


def run(text: str, settings: Settings | None = None, json: bool = False, out=None) -> Session:
    """Run command text in a new Session and return the Session (results in ``.results``)."""
    session = Session(settings=settings, json=json, out=out)
    session.run(text)
    return session
