"""Environments for the general simulator: the protocol, a plane wall, the Sec. VIII surfaces.

The public names live here; the implementation is in the private module
:mod:`~fti_analysis.env._environment`.

* :class:`Environment`: the protocol, ``force(t, p, v) -> 3-vector``, the force the
  robot exerts on the environment at the TCP (base frame), optionally ``fast()``;
* :class:`Wall`: a plane of any unit normal through a point, with stiffness and
  optional damping, for any force direction;
* :class:`SurfaceEnvironment`: :class:`fti_analysis.surfaces.FlatSurface` or
  :class:`~fti_analysis.surfaces.CurvedSheet` under the protocol;
* :func:`fast_force`: the hot-loop closure the simulator calls.

Why ``env`` and not ``environment`` (the name ``ARCHITECTURE.md`` gives): the module
:mod:`fti_analysis.environment` (the Sec. VII wall) still exists, and a package of
the same name would shadow it.  When the Sec. VII stack moves to ``paper/`` this
package can take the name ``environment`` (``env`` then re-exporting it).

Examples
--------
>>> from fti_analysis.env import Environment, Wall
>>> wall = Wall(normal=(0, 0, 1), point=(0, 0, 0.4), ke=1e5)
>>> isinstance(wall, Environment), wall.force(0.0, (0, 0, 0.3998), (0, 0, 0))[2].round(9)
(True, np.float64(-20.0))
"""

from ._environment import Environment, FastEnvForce, SurfaceEnvironment, Wall, fast_force

__all__ = ["Environment", "Wall", "SurfaceEnvironment", "fast_force", "FastEnvForce"]
