"""The named steps of ``simulate`` (fti_analysis.sim._simulate).

* ``simulate`` is its steps composed: ``_check_inputs``, ``_start``, ``_run_periods``,
  ``_assemble``; the steps called by hand give the same result bit for bit.
* ``_assemble``, which a compiled backend of the loop is to share, reads the rows as
  ``t, q, qd, tau, x, f, f_meas, fd, omega, contact``, and gives the same result from
  an array of rows as from the loop's list of tuples.
"""

from __future__ import annotations

import numpy as np

from fti_analysis.env import Wall
from fti_analysis.paper import experiments as ex
from fti_analysis.sim import simulate
from fti_analysis.sim._simulate import _assemble, _check_inputs, _run_periods, _start

SIGNALS = ("t", "q", "qd", "tau", "x", "f", "f_meas", "fd", "omega", "contact", "extra")


def _case():
    exp = ex.experiment("exp_flat")
    plant, ctrl, q0 = ex.build(exp)
    wall = Wall((0.0, 0.0, 1.0), (0.0, 0.0, exp.surface.z0), exp.surface.ke)
    return plant, ctrl, wall, q0, exp.sensor


def _record(t, controller):
    return (t, controller.fd)


def _same(a, b):
    for name in SIGNALS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert np.array_equal(x.view(np.uint8), y.view(np.uint8)), name
    for name in ("direction", "diverged", "t_diverged", "reason", "params"):
        assert getattr(a, name) == getattr(b, name), name


def test_simulate_is_its_steps_composed_bit_for_bit():
    plant, ctrl, wall, q0, sensor = _case()
    res = simulate(plant, ctrl, wall, q0, 0.3, sensor=sensor, n_sub=2, record=_record,
                   params={"run": "steps"})  # fmt: skip
    plant, ctrl, wall, q0, sensor = _case()
    inp = _check_inputs(plant, ctrl, wall, q0, 0.3, sensor, 2, None, 20.0, 5000.0, None,
                        _record, 10**6)  # fmt: skip
    rhs, state, q, qd, lo, hi = _start(plant, ctrl, sensor, inp)
    rows, extra, reason, t_div = _run_periods(rhs, ctrl, state, inp, q, qd, lo, hi, _record,
                                              None)  # fmt: skip
    assert len(rows) == inp.steps == 61 and reason is None and t_div is None
    by_hand = _assemble(rows, inp.n, inp.direction, reason, t_div, {"run": "steps"}, extra)
    _same(res, by_hand)


def test_assemble_reads_the_row_layout_from_an_array_as_from_tuples():
    n = 2  # width 1 + 3 n + 12 = 19
    rows = [tuple(float(100 * k + c) for c in range(19)) for k in range(3)]
    rows = [r[:-1] + (float(k % 2),) for k, r in enumerate(rows)]  # contact column 0/1
    res = _assemble(rows, n, (0.0, 0.0, -1.0), "why", 0.25, None, None)
    assert res.t.tolist() == [0.0, 100.0, 200.0]
    assert res.q[0].tolist() == [1.0, 2.0] and res.qd[0].tolist() == [3.0, 4.0]
    assert res.tau[0].tolist() == [5.0, 6.0] and res.x[0].tolist() == [7.0, 8.0, 9.0]
    assert res.f[0].tolist() == [10.0, 11.0, 12.0]
    assert res.f_meas[0].tolist() == [13.0, 14.0, 15.0]
    assert (res.fd[0], res.omega[0]) == (16.0, 17.0)
    assert res.contact.tolist() == [False, True, False]
    assert res.diverged and (res.t_diverged, res.reason) == (0.25, "why")
    assert res.extra is None and res.params == {}
    from_array = _assemble(np.array(rows), n, (0.0, 0.0, -1.0), "why", 0.25, None, [(1.0,)] * 3)
    for name in SIGNALS[:-1]:
        assert np.array_equal(getattr(res, name), getattr(from_array, name)), name
    assert from_array.extra.shape == (3, 1)


def test_assemble_of_no_rows_is_an_empty_result_of_the_right_widths():
    # a run stopped at its first sample (t = 0), without ``record``
    res = _assemble([], 6, (0.0, 0.0, -1.0), "contact force 1000 N exceeds 500 N", 0.0,
                    None, None)  # fmt: skip
    assert res.t.shape == (0,) and res.q.shape == (0, 6) and res.f.shape == (0, 3)
    assert res.extra is None and res.diverged and res.t_diverged == 0.0
