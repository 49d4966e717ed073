"""Environments for the general simulator: the protocol, plane walls, the Sec. VIII surfaces.

The public names live here; the implementation is in the private modules
:mod:`~fti_analysis.env._environment`, :mod:`~fti_analysis.env._hunt_crossley` and
:mod:`~fti_analysis.env._surfaces`.

* :class:`Environment`: the protocol, ``force(t, p, v) -> 3-vector``, the force the
  robot exerts on the environment at the TCP (base frame), optionally ``fast()``;
* :class:`Wall`: a plane of any unit normal through a point, with stiffness and
  optional damping, for any force direction;
* :class:`HuntCrossleyWall`: the same plane with the Hunt-Crossley contact force
  ``k δ^n (1 + lam δ̇)`` (nonlinear spring, damping that grows with the penetration);
* :class:`FlatSurface`, :class:`CurvedSheet`: the surfaces of the Sec. VIII
  experiments (a plane and a bent sheet, stiffness and damping, their own ``fast()``),
  and :class:`SurfaceEnvironment`, either under the protocol;
* :func:`fast_force`: the hot-loop closure the simulator calls.

Why ``env`` and not ``environment`` (the name ``ARCHITECTURE.md`` gives): the paper's
catalogue has :mod:`fti_analysis.paper.environment` (the Sec. VII walls), and one
name for two things would mislead.

Examples
--------
>>> from fti_analysis.env import Environment, Wall
>>> wall = Wall(normal=(0, 0, 1), point=(0, 0, 0.4), ke=1e5)
>>> isinstance(wall, Environment), wall.force(0.0, (0, 0, 0.3998), (0, 0, 0))[2].round(9)
(True, np.float64(-20.0))
"""

from ._environment import Environment, FastEnvForce, SurfaceEnvironment, Wall, fast_force
from ._hunt_crossley import HuntCrossleyWall
from ._surfaces import TANH_SMALL, CurvedSheet, FastForce, FlatSurface

__all__ = [
    "Environment",
    "Wall",
    "HuntCrossleyWall",
    "SurfaceEnvironment",
    "FlatSurface",
    "CurvedSheet",
    "FastForce",
    "fast_force",
    "FastEnvForce",
    "TANH_SMALL",
]
