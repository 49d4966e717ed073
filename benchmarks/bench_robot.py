"""Benchmark of the general robot layer (fti_analysis.robot): hot-loop call times.

* 7 dof: the Panda of roboticstoolbox (``from_roboticstoolbox``, modified DH) and the
  same arm as a URDF (``to_urdf`` then ``from_urdf``: the general joint frames), their
  unchecked ``terms`` (D and h) and ``kin`` (pose, J, J'q'), against pinocchio's own
  ``rnea`` + ``crba`` + ``computeJointJacobians`` on that URDF, called from Python in
  the same run; beside it the full pinocchio equivalent of ``terms`` + ``kin`` (the
  frame Jacobian and the classical frame acceleration added) and the same with its
  results turned into the tuples that ``terms``/``kin`` return (what a pinocchio-backed
  arm would cost).  The goal is within 3x of pinocchio.
* 6 dof: the KUKA KR16-2 URDF of rtb-data (``from_urdf``) against pinocchio; the PUMA
  560 ``SerialArm`` against roboticstoolbox's ``inertia`` + ``rne`` (+ ``jacob0``).

The pinocchio-backed arm's ``kin`` right after ``terms`` at the same state (what a
controller step or an RK4 stage does, and what the ``terms + kin`` rows time) reuses
what ``terms`` left in pinocchio's data (:mod:`fti_analysis.robot._pinocchio`); its
``terms`` alone and ``kin`` alone (no ``terms`` before it) are timed as well.

Run: ``python benchmarks/bench_robot.py``; the output is committed in
``benchmarks/results/bench_robot.txt``.  The rows of each 7-/6-dof section are timed
interleaved, round after round, in blocks of about 0.5 ms each (``time.perf_counter``),
and each row is its best block: on a shared machine the load drifts by up to 2x;
timing the rows one after the other put different loads under the two sides of a
ratio, and blocks of a fixed count of calls (long for the slow rows) are cut by the
scheduler more often on the slow side (measured: backend / pinocchio 3.7 with blocks
of 2000 calls against 2.8 with blocks of 0.5 ms, in the same minutes).
"""

from __future__ import annotations

import platform
import tempfile
import time
from pathlib import Path

import numpy as np
from _timing import best


def _us(t: float) -> str:
    return f"{t * 1e6:9.2f} us"


def _block(fn, number: int) -> float:
    t0 = time.perf_counter()
    for _ in range(number):
        fn()
    return (time.perf_counter() - t0) / number


def _interleaved(fns: dict, rounds: int = 200, block: float = 5e-4) -> dict:
    """Best time per call of each function, timed round after round side by side.

    Each block of calls lasts about ``block`` seconds whatever the function: blocks of
    a fixed count would make the slower function's blocks longer, and so likelier to
    be cut by the scheduler on a loaded machine, which biases the ratios.
    """
    number = {key: max(20, int(block / _block(fn, 200))) for key, fn in fns.items()}
    out = dict.fromkeys(fns, float("inf"))
    for _ in range(rounds):
        for key, fn in fns.items():
            out[key] = min(out[key], _block(fn, number[key]))
    return out


def _pin_calls(pin, model, tip: str):
    data = model.createData()
    fid = model.getFrameId(tip)
    zero = np.zeros(model.nv)
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def minimal(q, v):
        pin.rnea(model, data, q, v, zero)
        pin.crba(model, data, q)
        pin.computeJointJacobians(model, data, q)

    def full(q, v):
        h = pin.rnea(model, data, q, v, zero)
        M = pin.crba(model, data, q)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        J = pin.getFrameJacobian(model, data, fid, lwa)
        pin.forwardKinematics(model, data, q, v, zero)
        a = pin.getFrameClassicalAcceleration(model, data, fid, lwa).vector
        return M, h, J, a, data.oMf[fid]

    def as_tuples(q, v):
        M, h, J, a, T = full(q, v)
        return (
            tuple(M.ravel().tolist()),
            tuple(h.tolist()),
            tuple(T.translation.tolist()),
            tuple(T.rotation.ravel().tolist()),
            tuple(J.ravel().tolist()),
            tuple(a.tolist()),
        )

    return minimal, full, as_tuples


def _section(title: str, arm, q, qd, pin, model, tip, rows: list) -> dict:
    from fti_analysis.robot import SerialArm

    terms, kin = arm.unchecked_functions()
    pin_arm = SerialArm(
        arm.links,
        tool=arm.tool,
        armature=arm.armature,
        gravity=arm.gravity_vector,
        base=arm.base,
        backend="pinocchio",
    )
    pterms, pkin = pin_arm.unchecked_functions()
    qt, vt = tuple(q.tolist()), tuple(qd.tolist())
    qt2 = tuple((q + 0.01).tolist())
    minimal, full, as_tuples = _pin_calls(pin, model, tip)
    t = _interleaved(
        {
            "terms": lambda: terms(qt, vt),
            "kin": lambda: kin(qt, vt),
            "ours": lambda: (terms(qt, vt), kin(qt, vt)),
            "ours_np": lambda: (terms(tuple(q.tolist()), tuple(qd.tolist())), kin(qt, vt)),
            "pin_min": lambda: minimal(q, qd),
            "pin_full": lambda: full(q, qd),
            "pin_tup": lambda: as_tuples(q, qd),
            "backend": lambda: (pterms(qt, vt), pkin(qt, vt)),
            "be_terms": lambda: pterms(qt, vt),
            # at another state than the terms before it: evaluated afresh
            "be_kin": lambda: pkin(qt2, vt),
        }
    )
    print(f"\n{title}")
    print(f"  ours: unchecked terms (D, h)                         {_us(t['terms'])}")
    print(f"  ours: unchecked kin (p, R, J, J'q')                  {_us(t['kin'])}")
    print(f"  ours: terms + kin                                    {_us(t['ours'])}")
    print(f"  ours: terms + kin, from numpy q, qd (tolist)         {_us(t['ours_np'])}")
    print(f"  pinocchio rnea + crba + computeJointJacobians        {_us(t['pin_min'])}")
    print(f"  pinocchio + frame J + classical frame acceleration   {_us(t['pin_full'])}")
    print(f"  pinocchio full, results as tuples (a pin-backed arm) {_us(t['pin_tup'])}")
    print(f"  SerialArm(backend='pinocchio') terms + kin           {_us(t['backend'])}")
    print(f"  SerialArm(backend='pinocchio') terms alone           {_us(t['be_terms'])}")
    print(f"  SerialArm(backend='pinocchio') kin alone (afresh)    {_us(t['be_kin'])}")
    r_min, r_full = t["ours"] / t["pin_min"], t["ours"] / t["pin_full"]
    r_tup = t["ours"] / t["pin_tup"]
    print(f"  ratio ours terms+kin / pinocchio rnea+crba+jacobians {r_min:9.2f}")
    print(f"  ratio ours terms+kin / pinocchio full equivalent     {r_full:9.2f}")
    print(f"  ratio ours terms+kin / pinocchio-backed (tuples)     {r_tup:9.2f}")
    r_be = t["backend"] / t["pin_min"]
    print(f"  ratio backend='pinocchio' / pinocchio rnea+crba+jac  {r_be:9.2f}")
    for label, r in (("generated code", r_min), ("backend='pinocchio'", r_be)):
        goal = "met" if r <= 3.0 else "MISSED"
        print(f"  goal within 3x of pinocchio rnea+crba+jacobians, {label}: {goal}")
    rows.append(
        (title.split(" (")[0], t["ours"], t["backend"], t["pin_min"], t["pin_full"], r_min, r_be)
    )
    return t


def main() -> None:
    import pinocchio as pin
    import roboticstoolbox as rtb

    from fti_analysis.paper.puma560 import Q_NOMINAL6, joint_friction6, true_arm6
    from fti_analysis.robot import (
        JointFriction,
        SerialArm,
        Tool,
        from_roboticstoolbox,
        from_urdf,
        to_urdf,
    )
    from fti_analysis.robot._codegen import compile_chain

    print(f"python {platform.python_version()}, numpy {np.__version__}, pin {pin.__version__}")
    print(f"roboticstoolbox {rtb.__version__}, machine {platform.machine()}")
    rows: list = []
    rng = np.random.default_rng(0)

    # --- 7 dof: the Panda -------------------------------------------------------------
    panda = from_roboticstoolbox(rtb.models.DH.Panda())
    q7 = np.array([0.1, -0.4, 0.2, -2.0, 0.3, 1.6, 0.5]) + rng.uniform(-0.1, 0.1, 7)
    qd7 = rng.uniform(-1.0, 1.0, 7)
    with tempfile.TemporaryDirectory() as tmp:
        path = to_urdf(panda, Path(tmp) / "panda.urdf")
        model7 = pin.buildModelFromUrdf(str(path))
        panda_urdf = from_urdf(path, "tcp", backend="codegen")
    _section("Panda DH (7 dof, modified DH, from_roboticstoolbox):", panda, q7, qd7, pin,
             model7, "tcp", rows)  # fmt: skip
    _section("Panda URDF (7 dof, general joint frames, from_urdf):", panda_urdf, q7, qd7, pin,
             model7, "tcp", rows)  # fmt: skip

    # --- 6 dof: the KUKA KR16-2 URDF ------------------------------------------------------
    import rtbdata

    kr16 = Path(rtbdata.__path__[0]) / "xacro/kuka_description/kuka_kr16/urdf/kr16_2.urdf"
    arm16 = from_urdf(kr16, "tool0", backend="codegen")
    q6 = rng.uniform(-1.0, 1.0, 6)
    qd6 = rng.uniform(-1.0, 1.0, 6)
    _section("KR16-2 URDF (6 dof, from_urdf):", arm16, q6, qd6, pin,
             pin.buildModelFromUrdf(str(kr16)), "tool0", rows)  # fmt: skip

    # --- 6 dof: the PUMA 560 against the toolbox ---------------------------------------------
    ref = true_arm6()
    coulomb, viscous = joint_friction6()
    puma = SerialArm(
        ref.links,
        tool=Tool(1.0, (0.0, 0.0, 0.1), (0.0, 0.0, 0.2)),
        friction=[JointFriction(c, v) for c, v in zip(coulomb, viscous, strict=True)],
    )
    q = np.array(Q_NOMINAL6) + np.array([0.1, -0.2, 0.3, 0.2, -0.1, 0.4])
    qd = np.array([0.3, -0.2, 0.5, 0.1, -0.4, 0.2])
    qt, vt = tuple(q.tolist()), tuple(qd.tolist())
    terms, kin = puma.unchecked_functions()
    t = {
        "terms": best(lambda: terms(qt, vt), 20000, 7),
        "both": best(lambda: (terms(qt, vt), kin(qt, vt)), 10000, 7),
        "inertia": best(lambda: puma.inertia(q), 5000, 7),
        "h": best(lambda: puma.h(q, qd), 5000, 7),
        "fd": best(lambda: puma.forward_dynamics(q, qd, np.zeros(6), np.ones(6)), 5000, 7),
    }
    toolbox = rtb.models.DH.Puma560()
    toolbox.payload(1.0, [0.0, 0.0, 0.1])
    toolbox = toolbox.nofriction(coulomb=True, viscous=True)
    zero = np.zeros(6)
    t["rtb"] = best(lambda: (toolbox.inertia(q), toolbox.rne(q, qd, zero)), 300, 5)
    t["rtb_j"] = best(
        lambda: (toolbox.inertia(q), toolbox.rne(q, qd, zero), toolbox.jacob0(q)), 300, 5
    )

    def cold() -> None:
        compile_chain.cache_clear()
        SerialArm(ref.links, tool=Tool(1.0, (0.0, 0.0, 0.1), (0.0, 0.0, 0.2)))

    t["cold"] = best(cold, 5, 3)
    print("\nPUMA 560 (6 dof, standard DH, SerialArm vs roboticstoolbox):")
    print(f"  SerialArm unchecked terms (D, h)                     {_us(t['terms'])}")
    print(f"  SerialArm terms + kin                                {_us(t['both'])}")
    print(f"  SerialArm checked inertia                            {_us(t['inertia'])}")
    print(f"  SerialArm checked h                                  {_us(t['h'])}")
    print(f"  SerialArm forward_dynamics (with wrench)             {_us(t['fd'])}")
    print(f"  roboticstoolbox inertia + rne                        {_us(t['rtb'])}")
    print(f"  ratio roboticstoolbox inertia+rne / SerialArm terms  {t['rtb'] / t['terms']:9.1f}")
    print(f"  roboticstoolbox inertia + rne + jacob0               {_us(t['rtb_j'])}")
    print(f"  ratio toolbox inertia+rne+jacob0 / SerialArm t+kin   {t['rtb_j'] / t['both']:9.1f}")
    print(f"  generation + compilation of a new arm                {t['cold'] * 1e3:9.1f} ms")

    print("\nsummary, terms + kin (us) against pinocchio rnea+crba+computeJointJacobians (min)")
    print("and its full equivalent with frame J and J'q' (full), same run:")
    print(
        "  arm            codegen  backend=pin   pin min  pin full   codegen/min  codegen/full"
        "  backend/min  backend/full"
    )
    for name, ours, be, pmin, pfull, rmin, rbe in rows:
        print(
            f"  {name:12s} {ours * 1e6:9.2f} {be * 1e6:12.2f} {pmin * 1e6:9.2f} {pfull * 1e6:9.2f}"
            f" {rmin:13.2f} {ours / pfull:13.2f} {rbe:12.2f} {be / pfull:13.2f}"
        )


if __name__ == "__main__":
    main()
