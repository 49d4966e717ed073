"""Bad-input cases of the contact transition ("design: ...").

Every parameter of ``ForceLoop.approach_response``, ``ForceLoop.approach_speed_limit``
and the approach and impedance options of ``ForceLoop.design`` against every bad
value: a clear error naming the parameter, or a legal call whose numbers are finite
(``"prop"``).  The loop is the KR210-like one of notebook 10's one-axis part (m = 200,
b = 6000, 500 Hz, the JR3-like sensor), on one stiffness so that each case is short.
"""

from __future__ import annotations

from bad_input_cases._values import BAD

LOOP = (
    "from fti_analysis.design import ForceLoop, Sensor\n"
    "loop = ForceLoop(200.0, 6000.0, 0.002, sensor=Sensor(31.25, 1))\n"
)
#: the numbers of a response that must be finite when it is accepted
RESP = (
    "\n_out = [r.peak_force, r.time_off_wall, float(r.force.max()), r.impact_time, "
    "len(r.contact_loss_times)]"
)

APPROACH = {
    "eta": 0.003,
    "ke": 2e5,
    "speed": 0.01,
    "fd": 20.0,
    "duration": 0.5,
    "contact_threshold": 1.0,
    "phase": 0.5,
    "return_speed": 0.003,
    "cycle": False,
}
LIMIT = {
    "eta": 0.003,
    "ke_min": 2e5,
    "ke_max": 2e5,
    "fd": 20.0,
    "contact_threshold": 1.0,
    "phase": 0.5,
    "return_speed": 0.003,
    "num": 1,
    "full_output": False,
}
DESIGN = {
    "approach_speed": 0.01,
    "fd": 20.0,
    "contact_threshold": 1.0,
    "b_range": (4000.0, 8000.0),
    "m_range": (150.0, 250.0),
}
POSITIONAL = {"eta", "ke", "ke_min", "ke_max"}


def _call(method: str, args: dict, name: str, bad: str) -> str:
    pos, kw = [], []
    for k, v in args.items():
        text = bad if k == name else repr(v)
        (pos if k in POSITIONAL else kw).append(text if k in POSITIONAL else f"{k}={text}")
    return f"loop.{method}({', '.join(pos + kw)})"


def cases(add) -> None:
    """Add every case, each id prefixed "design: " (``--only "design: "`` runs them)."""
    for name in APPROACH:
        for label, bad in BAD.items():
            call = _call("approach_response", APPROACH, name, bad)
            add(f"design: approach_response {name}={label}", LOOP + f"r = {call}" + RESP,
                "prop", name)  # fmt: skip
    for name in LIMIT:
        for label, bad in BAD.items():
            call = _call("approach_speed_limit", LIMIT, name, bad)
            add(f"design: approach_speed_limit {name}={label}", LOOP + f"_out = {call}",
                "prop", name)  # fmt: skip
    for name in DESIGN:
        for label, bad in BAD.items():
            args = dict(DESIGN)
            if name in ("b_range", "m_range"):
                others = [k for k in ("b_range", "m_range") if k != name]
                for k in others:
                    args.pop(k)
            call = _call("design", {"ke_min": 2e5, "ke_max": 2e5} | args, name, bad)
            code = (
                LOOP + f"d = {call}\n"
                "_out = [d.eta_star, d.approach_speed_limit if d.approach_speed_limit is not None "
                "else 0.0, d.decay_rate if d.feasible else 0.0]"
            )
            add(f"design: design {name}={label}", code, "prop", name)
