"""RecordFields: what a run records beside the general signals, named (private module).

``simulate(..., record=)`` takes any ``record(t, controller) -> tuple``; a
:class:`RecordFields` names controller fields instead, so that the compiled loop
(:mod:`fti_analysis.sim._compiled`) records them too, from the same floats.
"""

from __future__ import annotations

__all__ = ["RecordFields", "RECORD_FIELDS"]

#: The fields a :class:`RecordFields` may name, and their lengths.
RECORD_FIELDS = {"xd": 3, "xr": 3, "eo": 3}


class RecordFields:
    """``record=`` of :func:`~fti_analysis.sim.simulate`: named controller fields per sample.

    Parameters
    ----------
    *names : {"xd", "xr", "eo"}
        In the order wanted: ``"xd"`` the TCP velocity the controller computed
        (``controller.xd``, 3 floats), ``"xr"`` the reference position at the sample
        (``controller.reference.floats(t)[0]``), ``"eo"`` the orientation error
        (``controller.eo``).

    Raises
    ------
    ValueError
        No name, an unknown or a repeated one.

    Examples
    --------
    >>> rec = RecordFields("xr", "eo")
    >>> rec, rec.width
    (RecordFields('xr', 'eo'), 6)
    """

    def __init__(self, *names: str) -> None:
        if not names:
            raise ValueError(f"RecordFields needs at least one of {sorted(RECORD_FIELDS)}")
        for name in names:
            if not isinstance(name, str) or name not in RECORD_FIELDS:
                raise ValueError(f"names must be among {sorted(RECORD_FIELDS)}, got {name!r}")
        if len(set(names)) != len(names):
            raise ValueError(f"names must not repeat, got {names!r}")
        self.names = tuple(names)

    @property
    def width(self) -> int:
        """Floats per sample."""
        return sum(RECORD_FIELDS[name] for name in self.names)

    def __repr__(self) -> str:
        return f"RecordFields({', '.join(map(repr, self.names))})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, RecordFields) and other.names == self.names

    def __hash__(self) -> int:
        return hash(self.names)

    def __call__(self, t: float, controller) -> tuple:
        """The fields after the controller's step at ``t``."""
        out: list = []
        for name in self.names:
            if name == "xd":
                out.extend(controller.xd)
            elif name == "eo":
                out.extend(controller.eo)
            else:
                out.extend(controller.reference.floats(t)[0])
        return tuple(out)
