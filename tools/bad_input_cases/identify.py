"""Bad-input cases of the contact identification, ``fti_analysis.identify`` ("identify: ...").

Every parameter of ``identify``, ``identify_contact``, ``detect_contact``,
``fit_kelvin_voigt``, ``fit_hunt_crossley``, ``fit_sensor``, ``noise_std``,
``RecursiveLeastSquares`` (and its ``update``), the ``ContactLog`` constructors
(``ContactLog``, ``from_arrays``, ``from_csv``, ``from_dataframe``, ``from_bag``),
``ContactEstimate.ke_range`` / ``design_inputs`` / ``sensor`` and ``SensorFit.sensor``
against the checker's bad values, the arrays against bad arrays too (a NaN or an infinity
inside, too short, 2-D, empty, complex, numeric strings, None entries, huge, reversed or
constant), then bad files (CSV) and bags, and the ``identify`` command's options.

Expected: a clear error naming the parameter (a bad array, a flag that is not True or
False, a number where none can be meant), or, where the value is odd but usable
(``"prop"``), a legal call whose numbers are finite.  Names are matched as words
(``t`` in "t must be 1-D" or "column 't'", not in "the").  A missing file's
FileNotFoundError (an OSError, the documented error of opening a file) is re-raised as
a ValueError for the checker, and must name the path.

The log is a synthetic Kelvin-Voigt press (k_e = 4e4 N/m, b_e = 100 N s/m, the surface
at 10 mm) through a 30 Hz first-order sensor 2 ticks late at 1 kHz, 700 samples, 0.05 N
noise: ``identify`` takes about half a second on it.
"""

from __future__ import annotations

import re

from bad_input_cases._values import BAD

#: The values a second path through the same check still meets.
FEW = {k: BAD[k] for k in ("nan", "-1", "str", "None")}

PRE = r'''
import math, os, tempfile, pathlib
import numpy as np
from scipy.signal import lfilter
from fti_analysis.identify import *
from fti_analysis.identify import ContactEstimate, SensorFit
os.chdir(tempfile.mkdtemp())
tmp = pathlib.Path(tempfile.mkdtemp())

def _press(n=700, sub=50, T=1e-3, v=0.05, depth=5e-4, tc=0.15, seed=0):
    tf = np.arange(n * sub) * (T / sub)
    s = np.clip(tf - tc, 0.0, None)
    e = np.exp(-s * v / depth)
    w = 2 * math.pi * 10.0
    x = np.where(tf < tc, 0.01 - v * (tc - tf),
                 0.01 + depth * (1 - e) + 1e-4 * np.sin(w * s) * (1 - e) ** 2)
    xd = np.where(tf < tc, v, v * e + 1e-4 * (w * np.cos(w * s) * (1 - e) ** 2
                                             + np.sin(w * s) * 2 * (1 - e) * e * v / depth))
    true = np.where(x > 0.01, np.maximum(4e4 * (x - 0.01) + 100.0 * xd, 0.0), 0.0)
    a = math.exp(-(T / sub) * 2 * math.pi * 30.0)
    y = lfilter([1 - a], [1, -a], true)[::sub]
    f = np.r_[0.0, 0.0, y[:-2]] + 0.05 * np.random.default_rng(seed).standard_normal(n)
    return tf[::sub], f, x[::sub], xd[::sub]

def _with(a, i, v):
    a = np.array(a, dtype=float)
    a[i] = v
    return a

t, f, x, xd = _press()
x_cmd = x + 1e-4
u = 20.0 + 0.0 * t
log = ContactLog.from_arrays(t, f, x, xd)
on = f > 1.0                                   # the samples in contact
xc, xdc, fc = x[on], xd[on], f[on]
kv = fit_kelvin_voigt(xc, xdc, fc)
'''
#: the estimate of the log (about half a second)
EST = PRE + "e = identify(log)\n"

#: what an accepted result must give, finite
LOG_OUT = "_out = [_l.t, _l.f, _l.x, _l.xd, _l.x_cmd, _l.u, len(_l), _l.dt]"
EST_OUT = (
    "_out = [_e.kelvin_voigt.ke, _e.kelvin_voigt.be, _e.kelvin_voigt.surface, _e.surface, "
    "_e.bias, _e.threshold, _e.fd, list(_e.ke_range(_e.confidence)), _e.kelvin_voigt.cov, "
    "len(_e.segments)]\n"
    "if _e.hunt_crossley is not None:\n"
    "    _h = _e.hunt_crossley\n"
    "    _out += [_h.k, _h.n, _h.lam, _h.surface, _h.cov]\n"
    "if _e.sensor_fit is not None:\n"
    "    _out += [_e.sensor_fit.tau, _e.sensor_fit.delay_samples, _e.sensor_fit.rss]"
)
KV_OUT = "_out = [_k.ke, _k.be, _k.surface, _k.cov, _k.sigma, _k.rss, _k.aic]"
HC_OUT = "_out = [_h.k, _h.n, _h.lam, _h.surface, _h.cov, _h.sigma, _h.rss, _h.aic]"
SF_OUT = (
    "_c = _s.contact\n"
    "_out = [_s.T, _s.delay_samples, _s.tau, _s.rss, list(_s.rss_by_delay), _c.surface, "
    "_c.cov, getattr(_c, 'ke', None), getattr(_c, 'k', None)]"
)
SEG_OUT = "_out = [[s.start, s.stop, s.t_onset] for s in _segs] + [_thr]"
RLS_OUT = "_out = [_r.theta, _r.P, _r.samples]"

#: Bad arrays, as code built from the good one ``{g}``, and whether an error is the only
#: right answer ("error") or an odd but usable array may pass ("prop"); "ok": legal.
ARRAYS = {
    "scalar": ("5.0", "error"),
    "empty": ("[]", "error"),
    "short": ("{g}[:-1]", "error"),
    "2-D": ("np.asarray({g})[:, None]", "error"),
    "nan entry": ("_with({g}, 7, float('nan'))", "error"),
    "inf entry": ("_with({g}, 7, float('inf'))", "error"),
    "complex": ("np.asarray({g}) + 1j", "error"),
    "numeric strings": ("np.asarray({g}).astype(str)", "error"),
    "None entries": ("[None] * len({g})", "error"),
    "bools": ("np.ones(len({g}), dtype=bool)", "prop"),
    "huge": ("np.asarray({g}) * 1e300", "prop"),
    "as a list": ("list({g})", "ok"),
}
#: ... and for a time column
TIMES = {
    **ARRAYS,
    "reversed": ("np.asarray({g})[::-1]", "error"),
    "constant": ("np.full(len({g}), 1.0)", "error"),
}


def _word(name: str) -> str:
    """The checker's pattern for ``name`` as a word of the message."""
    return r"re:(?<![\w.])" + re.escape(name) + r"(?![\w(])"


def _expect(kind: str, name: str, *more: str) -> tuple:
    names = (_word(name), *more)
    return ("ok",) if kind == "ok" else (kind, *names)


def _scalar_kind(label: str, optional: bool = False) -> str:
    """A number parameter: NaN, infinities, a string, a complex number and a list must
    be refused; 0, -1, 1e300 and a bool may be legal (or refused); None is legal where
    it is the default."""
    if label == "None":
        return "prop" if optional else "error"
    return "error" if label in ("nan", "inf", "-inf", "str", "complex", "list") else "prop"


def _flag_kind(label: str) -> str:
    """A flag: True or False only."""
    return "ok" if label == "bool" else "error"


def _call(fn: str, args: dict, name: str, value: str, npos: int) -> str:
    parts = []
    for i, (k, v) in enumerate(args.items()):
        text = value if k == name else v
        parts.append(text if i < npos else f"{k}={text}")
    return f"{fn}({', '.join(parts)})"


#: What the fits call the arrays in their messages (the position, the velocity, ...).
SYN = {"x": ("re:position|penetration",), "xd": ("re:velocity",),
       "f": ("re:force|stiffness|no contact",), "t": ("re:uniformly sampled",)}  # fmt: skip


def _arrays(add, cid: str, pre: str, fn: str, args: dict, npos: int, out: str,
            names: tuple, kinds=None, more=None) -> None:  # fmt: skip
    """Each array parameter in ``names`` against the bad arrays (``kinds``: other
    expectations by (name, label); ``more``: other names the message may use)."""
    for name in names:
        values = TIMES if name == "t" else ARRAYS
        for label, (code, kind) in values.items():
            kind = (kinds or {}).get((name, label), kind)
            bad = code.format(g=args[name])
            call = _call(fn, args, name, bad, npos)
            add(f"identify: {cid} {name}=array {label}", pre + f"_r = {call}\n" + out,
                *_expect(kind, name, *(more or {}).get(name, ())))  # fmt: skip


# -- the log ------------------------------------------------------------------------------


def _contact_log(add) -> None:
    cols = {"t": "t", "f": "f", "x": "x", "xd": "xd", "x_cmd": "x_cmd", "u": "u"}
    out = "_l = _r\n" + LOG_OUT
    for fn, values in (("ContactLog", BAD), ("ContactLog.from_arrays", FEW)):
        for name in cols:
            optional = name not in ("t", "f", "x")
            for label, bad in values.items():
                kind = _scalar_kind(label, optional)
                if label in ("0", "-1", "1e300", "bool"):
                    kind = "error"  # a scalar is not a column
                call = _call(fn, cols, name, bad, 0)
                add(f"identify: {fn} {name}={label}", PRE + f"_r = {call}\n" + out,
                    *_expect(kind, name, f"column '{name}'"))  # fmt: skip
        _arrays(add, fn, PRE, fn, cols, 0, out, tuple(cols) if fn == "ContactLog" else
                ("t", "f", "xd"), more={k: (f"column '{k}'",) for k in cols})  # fmt: skip
        for label, bad in BAD.items():
            kind = "ok" if label == "str" else "error"
            add(f"identify: {fn} source={label}",
                PRE + f"_r = {fn}(t, f, x, source={bad})\n" + out, *_expect(kind, "source"))
    # fewer samples than MIN_SAMPLES, a repeated time, ints
    add("identify: ContactLog 4 samples", PRE + "_r = ContactLog(t[:4], f[:4], x[:4])\n" + out,
        "error", "re:at least 5 samples")  # fmt: skip
    add("identify: ContactLog 5 samples", PRE + "_r = ContactLog(t[:5], f[:5], x[:5])\n" + out,
        "ok")  # fmt: skip
    add("identify: ContactLog t repeated", PRE + "_r = ContactLog(_with(t, 9, t[8]), f, x)\n"
        + out, "error", _word("t"))  # fmt: skip
    add("identify: ContactLog int columns",
        PRE + "_r = ContactLog(np.arange(10), np.arange(10), np.arange(10))\n" + out, "ok")
    add("identify: ContactLog int beyond float",
        PRE + "_r = ContactLog(t[:5], [10**400, 1, 2, 3, 4], x[:5])\n" + out,
        "error", _word("f"), "column 'f'")  # fmt: skip
    add("identify: ContactLog t = 1e300 spaced", PRE + "_r = ContactLog(np.arange(6) * 1e300, "
        "f[:6], x[:6])\n" + out, "prop", _word("t"), "column 't'")  # fmt: skip


#: A call whose OSError (a missing file, a folder) is re-raised as a ValueError.
WRAP = "try:\n    _r = {call}\nexcept OSError as exc:\n    raise ValueError(str(exc)) from None\n"

CSV_ARGS = {"path": "p", "columns": "None", "axis_sign": "1.0", "sign": "1.0", "delimiter": "','"}
CSV_WRITE = "p = log.to_csv(tmp / 'log.csv')\n"


def _csv_text(add, label: str, text: str, *expect) -> None:
    add(f"identify: ContactLog.from_csv file {label}",
        PRE + f"p = tmp / 'bad.csv'\np.write_text({text!r})\n"
        "try:\n    _r = ContactLog.from_csv(p)\nexcept OSError as exc:\n"
        "    raise ValueError(str(exc)) from None\n_l = _r\n" + LOG_OUT, *expect)  # fmt: skip


def _from_csv(add) -> None:
    out = "_l = _r\n" + LOG_OUT
    wrap = WRAP
    for name in CSV_ARGS:
        for label, bad in BAD.items():
            if name == "path":
                kind = "error"
                extra = ("re:'x'|x: |\\bx\\b",) if label == "str" else ()
            elif name == "columns":
                kind = "ok" if label == "None" else "error"
                extra = ()
            elif name in ("axis_sign", "sign"):
                kind = "ok" if label == "-1" else "error"  # -1.0: legal
                extra = ()
            elif label == "str":  # delimiter 'x': legal, the header then has no 't'
                kind = "prop"
                extra = ("re:column 't'",)
            else:
                kind = "error"
                extra = ()
            call = _call("ContactLog.from_csv", CSV_ARGS, name, bad, 1)
            add(f"identify: ContactLog.from_csv {name}={label}",
                PRE + CSV_WRITE + wrap.format(call=call) + out,
                *_expect(kind, name, *extra))  # fmt: skip
    for name in ("axis_sign", "sign"):
        for label, value in (("2.0", "2.0"), ("0.5", "0.5"), ("-1 (an int)", "-1"),
                             ("np.float64(-1.0)", "np.float64(-1.0)")):  # fmt: skip
            kind = "ok" if value in ("-1", "np.float64(-1.0)") else "error"
            call = _call("ContactLog.from_csv", CSV_ARGS, name, value, 1)
            add(f"identify: ContactLog.from_csv {name}={label}",
                PRE + CSV_WRITE + f"_r = {call}\n" + out, *_expect(kind, name))
    for label, cols, kind, want in (
        ("unknown key", "{'q': 't'}", "error", "q"),
        ("a name not in the file", "{'t': 'time'}", "error", "time"),
        ("a number for a name", "{'t': 5}", "error", "t"),
        ("a list", "[('t', 't')]", "error", "columns"),
        ("f on x", "{'f': 'x'}", "ok", ""),
        ("x_cmd not in the file", "{'x_cmd': 'cmd'}", "error", "cmd"),
    ):  # fmt: skip
        add(f"identify: ContactLog.from_csv columns {label}",
            PRE + CSV_WRITE + f"_r = ContactLog.from_csv(p, {cols})\n" + out,
            *(("ok",) if kind == "ok" else ("error", _word(want), f"'{want}'")))  # fmt: skip
    for label, delim in (("';' on a ',' file", "';'"), ("two characters", "',,'"),
                         ("empty", "''"), ("tab", "'\\t'")):  # fmt: skip
        kind = "error"
        add(f"identify: ContactLog.from_csv delimiter {label}",
            PRE + CSV_WRITE + f"_r = ContactLog.from_csv(p, delimiter={delim})\n" + out,
            kind, _word("delimiter"), "re:column 't'|'t'")  # fmt: skip
    head = "t,f,x\n"
    rows = "".join(f"{i * 1e-3},{i},{i * 1e-4}\n" for i in range(6))
    _csv_text(add, "empty", "", "error", "re:header|bad.csv")
    _csv_text(add, "header only", head, "error", "re:at least 5 samples|bad.csv")
    _csv_text(add, "comments and blanks", "# a log\n\n" + head + rows + "\n", "ok")
    _csv_text(add, "a cell not a number", head + rows + "0.007,abc,1\n", "error",
              "re:'abc'")  # fmt: skip
    _csv_text(add, "an empty cell", head + rows + "0.007,,1\n", "error", "re:empty|line 8")
    _csv_text(add, "a nan cell", head + rows + "0.007,nan,1\n", "error", "re:column 'f'")
    _csv_text(add, "an inf cell", head + rows + "0.007,1,inf\n", "error", "re:column 'x'")
    _csv_text(add, "a 1e400 cell", head + rows + "0.007,1e400,1\n", "error", "re:column 'f'")
    _csv_text(add, "a short row", head + rows + "0.007,1\n", "error", "re:line 8")
    _csv_text(add, "a long row", head + rows + "0.007,1,2,3\n", "error", "re:line 8")
    _csv_text(add, "a missing column", "t,f\n" + "".join(f"{i},{i}\n" for i in range(6)),
              "error", "re:column 'x'")  # fmt: skip
    _csv_text(add, "a repeated column", "t,f,x,x\n" + "".join(f"{i},{i},{i},{i}\n"
              for i in range(6)), "error", "re:'x'")  # fmt: skip
    _csv_text(add, "time decreasing", head + "".join(f"{-i},{i},{i}\n" for i in range(6)),
              "error", _word("t"))  # fmt: skip
    _csv_text(add, "a byte-order mark", "\ufeff" + head + rows, "prop", "re:column 't'")
    _csv_text(add, "spaces around", " t , f , x \n" + rows.replace(",", " , "), "ok")
    for label, code in (("a folder", "tmp"), ("missing", "tmp / 'none.csv'"),
                        ("binary", "tmp / 'b.csv'")):  # fmt: skip
        add(f"identify: ContactLog.from_csv path {label}",
            PRE + "(tmp / 'b.csv').write_bytes(bytes(range(256)) * 4)\n"
            + wrap.format(call=f"ContactLog.from_csv({code})") + out,
            "error", "re:tmp|none.csv|b.csv|/tmp/")  # fmt: skip


def _from_dataframe(add) -> None:
    out = "_l = _r\n" + LOG_OUT
    df = PRE + "import pandas as pd\ndf = log.to_pandas()\n"
    for label, bad in BAD.items():
        add(f"identify: ContactLog.from_dataframe df={label}",
            df + f"_r = ContactLog.from_dataframe({bad})\n" + out, "error", _word("df"))
    for name in ("columns", "axis_sign", "sign"):
        for label, bad in FEW.items():
            legal = (name == "columns" and label == "None") or (name != "columns" and label == "-1")
            kind = "ok" if legal else "error"
            add(f"identify: ContactLog.from_dataframe {name}={label}",
                df + f"_r = ContactLog.from_dataframe(df, **{{{name!r}: {bad}}})\n" + out,
                *_expect(kind, name))  # fmt: skip
    for label, code, want in (
        ("a NaN", "df.assign(f=_with(df['f'], 3, float('nan')))", "column 'f'"),
        ("strings", "df.assign(f=df['f'].astype(str))", "'f'"),
        ("bools", "df.assign(x=df['x'] > 0.01)", "'x'"),
        ("no x", "df.drop(columns='x')", "'x'"),
        ("index unnamed", "df.reset_index(drop=True)", "'t'"),
    ):  # fmt: skip
        add(f"identify: ContactLog.from_dataframe {label}",
            df + f"_r = ContactLog.from_dataframe({code})\n" + out, "error", want)
    add("identify: ContactLog.from_dataframe t as a column",
        df + "_r = ContactLog.from_dataframe(df.reset_index())\n" + out, "ok")


BAG_ARGS = {
    "path": "bag", "wrench_topic": "'/ft_sensor/wrench'", "pose_topic": "'/tool_pose'",
    "joint_topic": "None", "robot": "None", "joint_names": "None", "command_topic": "None",
    "axis": "(0.0, 0.0, 1.0)", "force_axis": "None", "sign": "-1.0", "stamps": "'header'",
    "zero_time": "False",
}  # fmt: skip


def _from_bag(add) -> None:
    out = "_l = _r\n" + LOG_OUT
    bag = PRE + "bag = write_bag(tmp / 'run', ContactLog.from_arrays(t[:50], f[:50], x[:50]))\n"
    wrap = WRAP
    optional = {"pose_topic", "joint_topic", "robot", "joint_names", "command_topic",
                "force_axis"}  # fmt: skip
    for name in BAG_ARGS:
        values = BAD if name in ("wrench_topic", "axis", "sign", "stamps", "zero_time") else FEW
        for label, bad in values.items():
            if name == "zero_time":
                kind = _flag_kind(label)
            elif name == "sign" and label == "-1":
                kind = "ok"  # the default
            elif label == "None" and name in optional and name != "pose_topic":
                kind = "ok"
            else:
                kind = "error"
            more = ("re:joint_topic",) if name == "pose_topic" and label == "None" else ()
            if name == "path" and label == "str":
                more = ("re:no bag at x",)
            call = _call("ContactLog.from_bag", BAG_ARGS, name, bad, 2)
            add(f"identify: ContactLog.from_bag {name}={label}",
                bag + wrap.format(call=call) + out, *_expect(kind, name, *more))  # fmt: skip
    for label, kw, want in (
        ("wrench topic missing", "wrench_topic='/none'", "/none"),
        ("pose topic missing", "pose_topic='/none'", "/none"),
        ("wrench topic a pose", "wrench_topic='/tool_pose'", "/tool_pose"),
        ("command topic missing", "command_topic='/none'", "/none"),
        ("both pose and joints", "joint_topic='/joint_states'", "joint_topic"),
        ("axis 3", "axis=3", "axis"),
        ("axis zero vector", "axis=(0, 0, 0)", "axis"),
        ("axis 2-vector", "axis=(0, 1)", "axis"),
        ("sign 0", "sign=0", "sign"),
        ("stamps 'Bag'", "stamps='Bag'", "stamps"),
        ("path missing", "path=tmp / 'none'", "none"),
        ("path a file", "path=tmp / 'f.txt'", "f.txt"),
    ):  # fmt: skip
        args = dict(BAG_ARGS)
        key, value = kw.split("=", 1)
        args[key] = value
        call = f"ContactLog.from_bag({', '.join(f'{k}={v}' for k, v in args.items())})"
        add(f"identify: ContactLog.from_bag {label}",
            bag + "(tmp / 'f.txt').write_text('x')\n" + wrap.format(call=call) + out,
            "error", _word(want), f"'{want}'")  # fmt: skip
    add("identify: ContactLog.from_bag axis=(0, 0, -1) force_axis=2",
        bag + "_r = ContactLog.from_bag(bag, '/ft_sensor/wrench', pose_topic='/tool_pose', "
        "axis=(0, 0, -1), force_axis=2)\n" + out, "ok")  # fmt: skip


# -- the fits ------------------------------------------------------------------------------


def _identify(add) -> None:
    args = {"log": "log", "threshold": "None", "confidence": "0.95", "hunt_crossley": "True",
            "sensor": "True", "max_delay": "10", "bias": "None"}  # fmt: skip
    out = "_e = _r\n" + EST_OUT
    for name in args:
        for label, bad in BAD.items():
            if name == "log":
                kind = "error"
            elif name in ("hunt_crossley", "sensor"):
                kind = _flag_kind(label)
            elif name == "max_delay":
                kind = "prop" if label == "0" else "error"  # an integer 0 ... 64
            elif name == "confidence":
                kind = "prop" if label == "None" else "error"  # in (0, 1)
            else:
                kind = _scalar_kind(label, optional=True)
            call = _call("identify", args, name, bad, 1)
            add(f"identify: identify {name}={label}", PRE + f"_r = {call}\n" + out,
                *_expect(kind, name))  # fmt: skip
    for label, kw, kind in (
        ("confidence=1", "confidence=1.0", "error"),
        ("confidence=1e-300", "confidence=1e-300", "prop"),
        ("confidence=0.999999", "confidence=0.999999", "ok"),
        ("max_delay=64", "max_delay=64", "ok"),
        ("max_delay=65", "max_delay=65", "error"),
        ("max_delay=2.0", "max_delay=2.0", "prop"),
        ("max_delay=np.int64(3)", "max_delay=np.int64(3)", "ok"),
        ("max_delay=10**30", "max_delay=10**30", "error"),
        ("threshold=1e-300", "threshold=1e-300", "prop"),
        ("threshold=25 (above most)", "threshold=25.0", "prop"),
        ("bias=np.float64(0.1)", "bias=np.float64(0.1)", "ok"),
        ("hunt_crossley=np.bool_(True)", "hunt_crossley=np.bool_(True)", "prop"),
        ("hunt_crossley=1", "hunt_crossley=1", "error"),
        ("sensor=0 (an int)", "sensor=0", "error"),
    ):  # fmt: skip
        name = kw.split("=")[0]
        add(f"identify: identify {label}", PRE + f"_r = identify(log, {kw})\n" + out,
            *_expect(kind, name))  # fmt: skip
    for label, code, kind, want in (
        ("log=ContactEstimate", "identify(identify(log))", "error", "log"),
        ("log=dict", "identify(log.to_dict())", "error", "log"),
        ("no contact", "identify(ContactLog(t, 0.05 * np.sin(t * 1e3), x, xd))", "error",
         "re:no contact"),
        ("all in contact", "identify(ContactLog(t[200:], f[200:], x[200:], xd[200:]))", "prop",
         "re:contact|free"),
        ("x constant", "identify(ContactLog(t, f, 0 * x + 0.01, 0 * xd))", "error",
         "re:position|velocity|\\bx\\b"),
        ("force negated", "identify(ContactLog(t, -f, x, xd))", "prop", "re:contact|stiffness"),
        ("t jittered (not uniform)", "identify(ContactLog(t + 2e-4 * (np.arange(t.size) % 2), "
         "f, x, xd))", "prop", "re:uniform"),
        ("a 0.5 s gap in t", "identify(ContactLog(np.r_[t[:300], t[300:] + 0.5], f, x, xd))",
         "prop", "re:uniform"),
        ("30 samples", "identify(ContactLog(t[140:170], f[140:170], x[140:170], xd[140:170]))",
         "prop", "re:samples|max_delay"),
        ("noise-free", "identify(ContactLog(t, np.where(x > 0.01, 4e4 * (x - 0.01), 0.0), x, "
         "xd), sensor=False)", "prop", "re:rss|residual|log"),
        ("position in km (x 1e-3)", "identify(ContactLog(t, f, x * 1e-3, xd * 1e-3))", "ok", ""),
        ("force in MN (f 1e-6)", "identify(ContactLog(t, f * 1e-6, x, xd))", "ok", ""),
        ("t in years", "identify(ContactLog(t * 3e7, f, x, xd / 3e7))", "ok", ""),
    ):  # fmt: skip
        add(f"identify: identify {label}", PRE + f"_r = {code}\n" + out,
            *(("ok",) if kind == "ok" else (kind, _word(want) if not want.startswith("re:")
                                            else want)))  # fmt: skip


def _identify_contact(add) -> None:
    args = {"t": "t", "f": "f", "x": "x", "xd": "xd", "threshold": "None",
            "confidence": "0.95", "hunt_crossley": "True", "sensor": "True", "max_delay": "10",
            "bias": "None"}  # fmt: skip
    out = "_e = _r\n" + EST_OUT
    _arrays(add, "identify_contact", PRE, "identify_contact", args, 4, out,
            ("t", "f", "x", "xd"), more=SYN)  # fmt: skip
    for label, bad in FEW.items():
        for name in ("threshold", "confidence", "max_delay", "bias", "hunt_crossley", "sensor"):
            if name in ("hunt_crossley", "sensor"):
                kind = _flag_kind(label)
            elif name in ("threshold", "bias"):
                kind = _scalar_kind(label, optional=True)
            else:
                kind = "prop" if (label == "None" and name == "confidence") else "error"
            call = _call("identify_contact", args, name, bad, 4)
            add(f"identify: identify_contact {name}={label}", PRE + f"_r = {call}\n" + out,
                *_expect(kind, name))  # fmt: skip


def _detect_contact(add) -> None:
    args = {"t": "t", "f": "f", "threshold": "None", "min_samples": "5"}
    out = "_segs, _thr = _r\n" + SEG_OUT
    kinds = {("t", "reversed"): "prop", ("t", "constant"): "prop"}
    _arrays(add, "detect_contact", PRE, "detect_contact", args, 2, out, ("t", "f"),
            kinds=kinds, more=SYN)  # fmt: skip
    for name in ("threshold", "min_samples"):
        for label, bad in BAD.items():
            if name == "threshold":
                kind = _scalar_kind(label, optional=True)
            else:
                kind = "error" if label in ("nan", "inf", "-inf", "0", "-1", "str", "None",
                                            "bool", "complex", "list") else "prop"  # fmt: skip
            more = ("re:no contact",) if label in ("1e300", "inf") else ()
            call = _call("detect_contact", args, name, bad, 2)
            add(f"identify: detect_contact {name}={label}", PRE + f"_r = {call}\n" + out,
                *_expect(kind, name, *more))  # fmt: skip
    for label, code, kind, want in (
        ("min_samples=2.0", "detect_contact(t, f, 1.0, 2.0)", "prop", "min_samples"),
        ("min_samples=10**9", "detect_contact(t, f, 1.0, 10**9)", "error",
         "re:no contact|min_samples"),
        ("min_samples=np.int64(5)", "detect_contact(t, f, 1.0, np.int64(5))", "ok", ""),
        ("2 samples", "detect_contact(t[:2], f[:2], 1.0)", "error", "re:samples"),
        ("threshold below every force", "detect_contact(t, f, -1e3)", "ok", ""),
        ("a log all in free space (default threshold)",
         "detect_contact(t, 0.05 * np.sin(t * 1e3))", "error", "re:no contact"),
        ("constant force (default threshold)", "detect_contact(t, 0 * f + 5.0)", "error",
         "re:no contact"),
    ):  # fmt: skip
        add(f"identify: detect_contact {label}", PRE + f"_r = {code}\n" + out,
            *(("ok",) if kind == "ok" else (kind, want if want.startswith("re:")
                                            else _word(want))))  # fmt: skip


def _fits(add) -> None:
    args = {"x": "xc", "xd": "xdc", "f": "fc"}
    _arrays(add, "fit_kelvin_voigt", PRE, "fit_kelvin_voigt", args, 3, "_k = _r\n" + KV_OUT,
            ("x", "xd", "f"), more=SYN)  # fmt: skip
    for label, code, kind, want in (
        ("x constant", "fit_kelvin_voigt(0 * xc + 0.01, xdc, fc)", "error",
         "re:position|\\bx\\b"),
        ("xd constant", "fit_kelvin_voigt(xc, 0 * xdc + 0.01, fc)", "error",
         "re:velocity|\\bxd\\b"),
        ("f constant", "fit_kelvin_voigt(xc, xdc, 0 * fc + 20.0)", "prop", "re:stiffness|\\bf\\b"),
        ("f negated", "fit_kelvin_voigt(xc, xdc, -fc)", "error", "re:stiffness"),
        ("5 samples", "fit_kelvin_voigt(xc[:5], xdc[:5], fc[:5])", "error", "re:samples"),
        ("6 samples", "fit_kelvin_voigt(xc[:6], xdc[:6], fc[:6])", "prop", "re:samples"),
        ("lengths differ", "fit_kelvin_voigt(xc, xdc[:-1], fc)", "error", "re:\\bxd\\b"),
        ("noise-free", "fit_kelvin_voigt(xc, xdc, 4e4 * (xc - 0.01) + 100 * xdc)", "prop",
         "re:rss|residual"),
        ("x in km", "fit_kelvin_voigt(xc * 1e-3, xdc * 1e-3, fc)", "ok", ""),
    ):  # fmt: skip
        add(f"identify: fit_kelvin_voigt {label}", PRE + f"_k = {code}\n" + KV_OUT,
            *(("ok",) if kind == "ok" else (kind, want)))  # fmt: skip

    hc_args = {"x": "xc", "xd": "xdc", "f": "fc", "start": "None"}
    _arrays(add, "fit_hunt_crossley", PRE, "fit_hunt_crossley", hc_args, 3,
            "_h = _r\n" + HC_OUT, ("x", "xd", "f"), more=SYN)  # fmt: skip
    for label, bad in BAD.items():
        kind = "ok" if label == "None" else "error"
        add(f"identify: fit_hunt_crossley start={label}",
            PRE + f"_h = fit_hunt_crossley(xc, xdc, fc, start={bad})\n" + HC_OUT,
            *_expect(kind, "start"))  # fmt: skip
    for label, code, kind, want in (
        ("start=a HuntCrossleyFit", "fit_hunt_crossley(xc, xdc, fc, "
         "start=fit_hunt_crossley(xc, xdc, fc))", "error", "re:\\bstart\\b"),
        ("start=kv", "fit_hunt_crossley(xc, xdc, fc, start=kv)", "ok", ""),
        ("start with ke < 0", "fit_hunt_crossley(xc, xdc, fc, start=KelvinVoigtFit(-1e4, "
         "100.0, 0.01, np.eye(3), 0.1, 10, 1.0))", "prop", "re:\\bstart\\b|stiffness|ke"),
        ("start with ke = nan", "fit_hunt_crossley(xc, xdc, fc, start=KelvinVoigtFit("
         "float('nan'), 100.0, 0.01, np.eye(3), 0.1, 10, 1.0))", "error", "re:\\bstart\\b"),
        ("7 samples", "fit_hunt_crossley(xc[:7], xdc[:7], fc[:7])", "error", "re:samples"),
        ("x constant", "fit_hunt_crossley(0 * xc + 0.01, xdc, fc)", "error",
         "re:position|penetration|\\bx\\b"),
        ("f negated", "fit_hunt_crossley(xc, xdc, -fc)", "error", "re:stiffness|\\bf\\b"),
    ):  # fmt: skip
        add(f"identify: fit_hunt_crossley {label}", PRE + f"_h = {code}\n" + HC_OUT,
            *(("ok",) if kind == "ok" else (kind, want)))  # fmt: skip


def _fit_sensor(add) -> None:
    args = {"t": "t", "f": "f", "x": "x", "xd": "xd", "contact": "kv", "max_delay": "10",
            "confidence": "0.95"}  # fmt: skip
    out = "_s = _r\n" + SF_OUT
    _arrays(add, "fit_sensor", PRE, "fit_sensor", args, 5, out, ("t", "f", "x", "xd"),
            more=SYN)  # fmt: skip
    for name in ("contact", "max_delay", "confidence"):
        for label, bad in BAD.items():
            kind = "prop" if (name == "max_delay" and label == "0") else "error"
            call = _call("fit_sensor", args, name, bad, 5)
            add(f"identify: fit_sensor {name}={label}", PRE + f"_r = {call}\n" + out,
                *_expect(kind, name))  # fmt: skip
    for label, code, kind, want in (
        ("contact=ContactEstimate", "fit_sensor(t, f, x, xd, identify(log, sensor=False))",
         "error", "re:\\bcontact\\b"),
        ("contact=HuntCrossleyFit", "fit_sensor(t, f, x, xd, fit_hunt_crossley(xc, xdc, fc))",
         "ok", ""),
        ("contact with ke = nan", "fit_sensor(t, f, x, xd, KelvinVoigtFit(float('nan'), 100.0, "
         "0.01, np.eye(3), 0.1, 10, 1.0))", "error", "re:\\bcontact\\b|\\bke\\b"),
        ("contact with surface = inf", "fit_sensor(t, f, x, xd, KelvinVoigtFit(4e4, 100.0, "
         "float('inf'), np.eye(3), 0.1, 10, 1.0))", "error", "re:\\bcontact\\b|surface"),
        ("contact far off (surface 1 m away)", "fit_sensor(t, f, x, xd, KelvinVoigtFit(4e4, "
         "100.0, 1.0, np.eye(3), 0.1, 10, 1.0))", "prop", "re:\\bcontact\\b|rank|determine"),
        ("max_delay=64", "fit_sensor(t, f, x, xd, kv, max_delay=64)", "ok", ""),
        ("max_delay=65", "fit_sensor(t, f, x, xd, kv, max_delay=65)", "error",
         "re:\\bmax_delay\\b"),
        ("max_delay=2.0", "fit_sensor(t, f, x, xd, kv, max_delay=2.0)", "prop",
         "re:\\bmax_delay\\b"),
        ("max_delay=np.int64(3)", "fit_sensor(t, f, x, xd, kv, max_delay=np.int64(3))", "ok", ""),
        ("confidence=1", "fit_sensor(t, f, x, xd, kv, confidence=1.0)", "error",
         "re:\\bconfidence\\b"),
        ("t jittered", "fit_sensor(t + 2e-4 * (np.arange(t.size) % 2), f, x, xd, kv)",
         "error", "re:uniform|\\bt\\["),
        ("t reversed", "fit_sensor(t[::-1], f, x, xd, kv)", "error", "re:\\bt\\b|uniform"),
        ("29 samples (max_delay 10)", "fit_sensor(t[:29], f[:29], x[:29], xd[:29], kv)",
         "error", "re:\\bmax_delay\\b|samples"),
        ("lists", "fit_sensor(list(t), list(f), list(x), list(xd), kv)", "ok", ""),
    ):  # fmt: skip
        add(f"identify: fit_sensor {label}", PRE + f"_r = {code}\n" + out,
            *(("ok",) if kind == "ok" else (kind, want)))  # fmt: skip


def _noise_std(add) -> None:
    for label, bad in BAD.items():
        add(f"identify: noise_std f={label}", PRE + f"_out = noise_std({bad})", "error",
            _word("f"))  # fmt: skip
    for label, (code, kind) in ARRAYS.items():
        kind = "ok" if label == "short" else kind  # one array: no length to match
        add(f"identify: noise_std f=array {label}",
            PRE + f"_out = noise_std({code.format(g='f')})",
            *_expect(kind, "f"))  # fmt: skip
    add("identify: noise_std 2 samples", PRE + "_out = noise_std(f[:2])", "error", _word("f"))
    add("identify: noise_std 3 samples", PRE + "_out = noise_std(f[:3])", "ok")
    add("identify: noise_std constant", PRE + "_out = noise_std(0 * f + 1.0)", "ok")


def _rls(add) -> None:
    args = {"n": "3", "forgetting": "1.0", "p0": "1e8", "theta0": "None"}
    for name in args:
        for label, bad in BAD.items():
            if name == "n":
                kind = "error"
            elif name == "theta0":
                kind = "ok" if label == "None" else "error"
            else:
                kind = "error" if label != "1e300" else "prop"
            call = _call("RecursiveLeastSquares", args, name, bad, 1)
            add(f"identify: RecursiveLeastSquares {name}={label}",
                PRE + f"_r = {call}\n_r.update([1.0, 1.0, 0.1], 2.0)\n" + RLS_OUT,
                *_expect(kind, name))  # fmt: skip
    for label, kw, kind in (
        ("n=1", "n=1", "ok"),
        ("n=3.0", "n=3.0", "error"),
        ("n=np.int64(3)", "n=np.int64(3)", "prop"),
        ("n=10**5", "n=10**5", "error"),
        ("forgetting=1.5", "n=3, forgetting=1.5", "error"),
        ("forgetting=1e-300", "n=3, forgetting=1e-300", "prop"),
        ("p0=1e-300", "n=3, p0=1e-300", "prop"),
        ("theta0 of 2", "n=3, theta0=[1.0, 2.0]", "error"),
        ("theta0 with nan", "n=3, theta0=[1.0, 2.0, float('nan')]", "error"),
        ("theta0='abc'", "n=3, theta0='abc'", "error"),
        ("theta0=5.0", "n=3, theta0=5.0", "error"),
        ("theta0=np.zeros(3)", "n=3, theta0=np.zeros(3)", "ok"),
        ("theta0=[1e300]*3", "n=3, theta0=[1e300] * 3", "prop"),
    ):  # fmt: skip
        name = kw.split("=")[0] if "," not in kw else kw.split(", ")[1].split("=")[0]
        add(f"identify: RecursiveLeastSquares {label}",
            PRE + f"_r = RecursiveLeastSquares({kw})\n"
            "_r.update([1.0] * _r.n, 2.0)\n" + RLS_OUT, *_expect(kind, name))  # fmt: skip
    rls = PRE + "_r = RecursiveLeastSquares(3)\n"
    for name in ("phi", "y"):
        for label, bad in BAD.items():
            phi, y = ("[1.0, 1.0, 0.1]", "2.0")
            if name == "phi":
                phi = bad
                kind = "error"
            else:
                y = bad
                kind = "prop" if label in ("0", "-1", "1e300", "bool") else "error"
            add(f"identify: RecursiveLeastSquares.update {name}={label}",
                rls + f"_r.update({phi}, {y})\n" + RLS_OUT, *_expect(kind, name))  # fmt: skip
    for label, phi, y, kind, name in (
        ("phi of 2", "[1.0, 1.0]", "2.0", "error", "phi"),
        ("phi with nan", "[1.0, float('nan'), 0.1]", "2.0", "error", "phi"),
        ("phi with inf", "[1.0, float('inf'), 0.1]", "2.0", "error", "phi"),
        ("phi 1e300", "[1e300, 1.0, 0.1]", "2.0", "prop", "phi"),
        ("phi a string", "'abc'", "2.0", "error", "phi"),
        ("phi an array", "np.array([1.0, 1.0, 0.1])", "2.0", "ok", "phi"),
        ("phi a 2-D array", "np.ones((3, 1))", "2.0", "error", "phi"),
        ("y an array", "[1.0, 1.0, 0.1]", "np.array([2.0])", "prop", "y"),
        ("y 1e300 twice", "[1.0, 1.0, 0.1]", "1e300); _r.update([1.0, 2.0, 0.3], -1e300", "prop",
         "y"),
    ):  # fmt: skip
        add(f"identify: RecursiveLeastSquares.update {label}",
            rls + f"_r.update({phi}, {y})\n" + RLS_OUT, *_expect(kind, name))  # fmt: skip
    # a general-n update (n = 2: the loop, not the unrolled three)
    rls2 = PRE + "_r = RecursiveLeastSquares(2)\n"
    for label, phi, y, kind, name in (
        ("n=2 phi with nan", "[1.0, float('nan')]", "2.0", "error", "phi"),
        ("n=2 y nan", "[1.0, 1.0]", "float('nan')", "error", "y"),
        ("n=2 y str", "[1.0, 1.0]", "'x'", "error", "y"),
        ("n=2 phi of 3", "[1.0, 1.0, 1.0]", "2.0", "error", "phi"),
    ):  # fmt: skip
        add(f"identify: RecursiveLeastSquares.update {label}",
            rls2 + f"_r.update({phi}, {y})\n" + RLS_OUT, *_expect(kind, name))  # fmt: skip


def _estimate(add) -> None:
    for method in ("ke_range", "design_inputs"):
        for label, bad in BAD.items():
            kind = "error"
            out = ("_out = list(e.ke_range({v}))" if method == "ke_range" else
                   "_d = e.design_inputs({v})\n_out = [_d['ke_min'], _d['ke_max'], _d['T'], "
                   "_d['sensor'].cutoff_hz, _d['sensor'].delay_samples]")  # fmt: skip
            add(f"identify: ContactEstimate.{method} confidence={label}",
                EST + out.format(v=bad), *_expect(kind, "confidence"))  # fmt: skip
        for label, v, kind in (("1", "1.0", "error"), ("0.5", "0.5", "ok"),
                               ("1e-300", "1e-300", "prop"),
                               ("0.999999999", "0.999999999", "ok")):  # fmt: skip
            out = (f"_out = list(e.ke_range({v}))" if method == "ke_range" else
                   f"_d = e.design_inputs({v})\n_out = [_d['ke_min'], _d['ke_max']]")  # fmt: skip
            add(f"identify: ContactEstimate.{method} confidence={label}", EST + out,
                *_expect(kind, "confidence"))  # fmt: skip
    no = PRE + "e = identify(log, sensor=False)\n"
    add("identify: ContactEstimate.sensor without a sensor fit", no + "_out = e.sensor()",
        "error", _word("sensor"))  # fmt: skip
    add("identify: ContactEstimate.design_inputs without a sensor fit",
        no + "_d = e.design_inputs()\n_out = [_d['ke_min'], _d['ke_max'], _d['sensor'], _d['T']]",
        "ok")  # fmt: skip
    add("identify: ContactEstimate.sensor", EST + "_s = e.sensor()\n"
        "_out = [_s.cutoff_hz, _s.delay_samples]", "ok")  # fmt: skip
    add("identify: ContactEstimate.ke_range Hunt-Crossley",
        EST + "import dataclasses\ne = dataclasses.replace(e, model='hunt-crossley')\n"
        "_out = list(e.ke_range()) + list(e.ke_range(0.5))", "ok")  # fmt: skip


SF = {"T": "1e-3", "delay_samples": "2", "tau": "0.0053", "tau_interval": "(0.005, 0.0056)",
      "confidence": "0.95", "rss_by_delay": "(1.0, 1.0)", "rss": "1.0", "rows": "100"}  # fmt: skip


def _sensor_fit(add) -> None:
    out = "_s = _f.sensor()\n_out = [_s.cutoff_hz, _s.delay_samples]"
    for name in ("delay_samples", "tau"):
        for label, bad in BAD.items():
            kind = "prop" if label in ("0", "1e300", "bool") else "error"
            call = _call("SensorFit", SF, name, bad, 0)
            # the sensor's own names: its cut-off is 1/(2 pi tau)
            more = ("re:cutoff_hz",) if name == "tau" else ()
            add(f"identify: SensorFit.sensor {name}={label}", PRE + f"_f = {call}\n" + out,
                *_expect(kind, name, *more))  # fmt: skip
    for label, kw, kind, name in (
        ("delay_samples=1.5", "delay_samples=1.5", "error", "delay_samples"),
        ("delay_samples=10**9", "delay_samples=10**9", "error", "delay_samples"),
        ("tau=1e-300", "tau=1e-300", "prop", "tau"),
    ):  # fmt: skip
        args = dict(SF)
        key, value = kw.split("=", 1)
        args[key] = value
        add(f"identify: SensorFit.sensor {label}",
            PRE + f"_f = {_call('SensorFit', args, '', '', 0)}\n" + out,
            *_expect(kind, name, "re:cutoff_hz" if name == "tau" else "re:delay_samples"))
    add("identify: SensorFit.sensor fitted", EST + "_f = e.sensor_fit\n" + out, "ok")


# -- the command line ------------------------------------------------------------------------

#: The CLI called in the case's process: an error line "fti-analysis: error: ..." with exit
#: status 2 (argparse's own too) becomes a ValueError, as the checker's "cli:" cases.
CLI = PRE + r'''
import contextlib, io, re
from fti_analysis.cli import main
csv = log.to_csv(tmp / 'press.csv')
def cli(*argv):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            rc = main([str(a) for a in argv])
        except SystemExit as exc:  # argparse's own errors
            rc = exc.code
    if rc == 2:
        line = (err.getvalue().strip().splitlines() or [""])[-1]
        if not re.match(r"fti-analysis( \w+)?: error: ", line):
            raise RuntimeError("status 2 without an error line: " + line)
        raise ValueError(line)
    return rc
'''


def _cli(add) -> None:
    def call(label, argv, *expect, pre=""):
        add(f"identify: cli identify {label}",
            CLI + pre + f"_out = cli('identify', {argv})", *expect)  # fmt: skip

    for text in ("nan", "inf", "0", "1", "-1", "x", "1e300"):
        call(f"--confidence {text}", f"csv, '--confidence', {text!r}", "error", "--confidence")
    for text in ("-1", "65", "x", "2.5", "1e9"):
        call(f"--max-delay {text}", f"csv, '--max-delay', {text!r}", "error", "--max-delay")
    for text in ("w", "zz", "3", "+z", ""):
        call(f"--axis={text!r}", f"csv, '--axis={text}'", "error", "--axis")
    for text in ("0", "2", "x", "-1.5", "nan"):
        call(f"--sign {text}", f"csv, '--sign', {text!r}", "error", "--sign")
    for text in ("t", "=time", "t=", "q=time", "t=a,t=b", "t=nope", ","):
        call(f"--columns {text!r}", f"csv, '--columns', {text!r}", "error", "--columns",
             "re:'nope'")  # fmt: skip
    call("--format xml", "csv, '--format', 'xml'", "error", "--format")
    call("missing file", "tmp / 'none.csv'", "error", "none.csv")
    call("unknown suffix", "tmp / 'log.dat'", "error", "log.dat", "--format",
         pre="(tmp / 'log.dat').write_text('t,f,x')\n")  # fmt: skip
    call("an empty CSV", "tmp / 'e.csv'", "error", "e.csv", pre="(tmp / 'e.csv').write_text('')\n")
    call("a CSV read as a bag", "csv, '--format', 'bag'", "error", "press.csv")
    call("a folder read as a CSV", "tmp, '--format', 'csv'", "error", "--format", "folder")
    call("--wrench-topic on a CSV", "csv, '--wrench-topic', '/w'", "error", "--wrench-topic")
    bag = "bag = write_bag(tmp / 'run', log)\n"
    call("--wrench-topic missing", "bag, '--wrench-topic', '/none'", "error", "--wrench-topic",
         pre=bag)  # fmt: skip
    call("--pose-topic missing", "bag, '--pose-topic', '/none'", "error", "--pose-topic",
         pre=bag)  # fmt: skip
    call("--pose-topic the wrench", "bag, '--pose-topic', '/ft_sensor/wrench'", "error",
         "--pose-topic", pre=bag)  # fmt: skip
    call("--columns on a bag", "bag, '--columns', 't=a'", "error", "--columns", pre=bag)
    call("a bag", "bag", "ok", pre=bag)
    call("a bag --json", "bag, '--json'", "ok", pre=bag)
    call("a CSV --no-sensor", "csv, '--no-sensor'", "ok")
    call("no contact", "tmp / 'n.csv'", "error", "no contact",
         pre="ContactLog(t, 0.05 * np.sin(t * 1e3), x).to_csv(tmp / 'n.csv')\n")  # fmt: skip


def cases(add) -> None:
    """Add every case, each id prefixed "identify: " (``--only "identify: "`` runs them)."""
    _contact_log(add)
    _from_csv(add)
    _from_dataframe(add)
    _from_bag(add)
    _identify(add)
    _identify_contact(add)
    _detect_contact(add)
    _fits(add)
    _fit_sensor(add)
    _noise_std(add)
    _rls(add)
    _estimate(add)
    _sensor_fit(add)
    _cli(add)
