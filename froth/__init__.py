"""froth: a scripted geometry kernel for two-dimensional dry foams (Viscous Froth with surfactant)."""

from .build import build_foam
from .errors import FrothError
from .mesh import Foam
from .settings import Settings

__version__ = "0.1.0"
__all__ = ["Foam", "FrothError", "Settings", "build_foam", "__version__"]
