"""The pinocchio backend of SerialArm (private): the same kernels, evaluated by pinocchio.

:func:`pinocchio_functions` builds a ``pinocchio.Model`` from the constants of frames
``i'`` that :func:`fti_analysis.robot._codegen.build_chain` computes (a revolute-z joint
per link at the placement ``F_i``, the link's inertia, the tool lumped into the last
link, a ``tcp`` operational frame, gravity) and returns closures with the contracts of
:func:`fti_analysis.robot._codegen.compile_chain`: ``terms``, ``rne``, ``kin``,
``origins`` and ``potential``.  The armature goes into ``model.armature`` where this
pinocchio's ``crba`` and ``rnea`` add it (probed once: pin 4 does), else it is added
here.  The closures share one
``pinocchio.Data``: not for concurrent use from several threads.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ._codegen import _Chain


def import_pinocchio(what: str) -> Any:
    """``import pinocchio``, or ImportError naming the ``urdf`` extra."""
    try:
        import pinocchio
    except ImportError as exc:
        raise ImportError(
            f"{what} needs pinocchio: install the 'urdf' extra, "
            "pip install 'fti-analysis[urdf]' (the PyPI package 'pin')"
        ) from exc
    return pinocchio


def pinocchio_model(chain: _Chain) -> tuple[Any, int]:
    """The pinocchio model of a chain and the id of its ``tcp`` frame."""
    pin = import_pinocchio("backend='pinocchio'")
    model = pin.Model()
    parent = 0
    for i, link in enumerate(chain.links):
        placement = pin.SE3(np.array(link.R), np.array(link.p))
        j = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{i + 1}")
        m = link.m
        c = np.array(link.h) / m if m > 0.0 else np.zeros(3)
        xx, yy, zz, xy, yz, xz = link.inertia
        Io = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        Ic = Io - m * (c @ c * np.eye(3) - np.outer(c, c))
        model.appendBodyToJoint(j, pin.Inertia(m, c, Ic), pin.SE3.Identity())
        parent = j
    flange = pin.SE3(np.array(chain.flange[0]), np.array(chain.flange[1]))
    tcp = flange * pin.SE3(np.array(chain.tcp[0]), np.array(chain.tcp[1]))
    fid = model.addFrame(pin.Frame("tcp", parent, 0, tcp, pin.FrameType.OP_FRAME))
    model.gravity = pin.Motion(np.r_[-np.array(chain.acc0), 0.0, 0.0, 0.0])
    model.lowerPositionLimit[:] = -np.inf
    model.upperPositionLimit[:] = np.inf
    return model, fid


def pinocchio_functions(chain: _Chain) -> dict[str, Callable[..., tuple]]:
    """``terms``, ``rne``, ``kin``, ``origins``, ``potential`` evaluated by pinocchio."""
    pin = import_pinocchio("backend='pinocchio'")
    model, fid = pinocchio_model(chain)
    data = model.createData()
    n = model.nv
    armature = np.array([link.armature for link in chain.links])
    zero = np.zeros(n)
    q0 = pin.neutral(model)
    M_bare = pin.crba(model, data, q0).copy()
    tau_bare = pin.rnea(model, data, q0, zero, np.ones(n)).copy()
    model.armature[:] = armature
    data = model.createData()
    own = armature if np.any(armature) else None
    if own is not None:  # does this pinocchio add the armature itself?
        d_crba = np.diag(pin.crba(model, data, q0) - M_bare)
        d_rnea = pin.rnea(model, data, q0, zero, np.ones(n)) - tau_bare
        if np.allclose(d_crba, armature) and np.allclose(d_rnea, armature):
            own = None
        else:
            model.armature[:] = 0.0
            data = model.createData()
    step = n + 1
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    rnea, crba, gravity = pin.rnea, pin.crba, pin.computeGeneralizedGravity
    full_crba = int(pin.__version__.split(".")[0]) >= 3  # pin 2 filled the upper triangle
    flange = pin.SE3(np.array(chain.flange[0]), np.array(chain.flange[1]))

    def terms(q, qd):
        qa = np.asarray(q, dtype=float)
        h = rnea(model, data, qa, np.asarray(qd, dtype=float), zero)
        M = crba(model, data, qa)
        if not full_crba:
            M = np.triu(M) + np.triu(M, 1).T
        if own is not None:
            M.flat[::step] += own
        return tuple(M.ravel().tolist()), tuple(h.tolist())

    def rne(q, qd, qdd, gs):
        qa, a = np.asarray(q, dtype=float), np.asarray(qdd, dtype=float)
        tau = rnea(model, data, qa, np.asarray(qd, dtype=float), a)
        if own is not None:
            tau += own * a
        if gs != 1.0:
            tau -= (1.0 - gs) * gravity(model, data, qa)
        return tuple(tau.tolist())

    def kin(q, qd):
        qa = np.asarray(q, dtype=float)
        pin.forwardKinematics(model, data, qa, np.asarray(qd, dtype=float), zero)
        pin.computeJointJacobians(model, data)  # on the placements just computed
        T = pin.updateFramePlacement(model, data, fid)
        J = pin.getFrameJacobian(model, data, fid, lwa)
        a = pin.getFrameClassicalAcceleration(model, data, fid, lwa).vector
        return (
            tuple(T.translation.tolist()),
            tuple(T.rotation.ravel().tolist()),
            tuple(J.ravel().tolist()),
            tuple(a.tolist()),
        )

    def origins(q):
        pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
        T = pin.updateFramePlacement(model, data, fid)
        out = [data.oMi[j].translation for j in range(1, n + 1)]
        out += [(data.oMi[n] * flange).translation, T.translation]
        return tuple(np.concatenate(out).tolist())

    def potential(q):
        return (float(pin.computePotentialEnergy(model, data, np.asarray(q, dtype=float))),)

    return {
        "terms": terms,
        "rne": rne,
        "kin": kin,
        "origins": origins,
        "potential": potential,
        "source": "# evaluated by pinocchio (backend='pinocchio'): no generated source\n",
    }  # type: ignore[dict-item]
