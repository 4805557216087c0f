"""foamfiber: flexible fibres carried by OpenFOAM flows.

Subpackages
-----------
reference
    Pure-numpy implementation of the fibre model of ``docs/model.md``.
"""

from __future__ import annotations

__all__ = ["__version__"]

__version__ = "0.1.0"
