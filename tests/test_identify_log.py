"""ContactLog, the input side of identification: arrays, CSV, DataFrame and ROS 2 bags.

Round trips hold to what each format allows: a CSV exactly at the digits written
(``%.17g`` gives every float back), a bag's floats exactly (float64 in CDR, the axis
along x, y or z so that the projections are exact), its times within 1e-9 s (the
stamps hold integer nanoseconds: ``t`` is rounded to the nanosecond on writing and read
back as ``ns / 1e9``).  Every refused input names what is wrong.
"""

from __future__ import annotations

import sys
import types

import numpy as np
import pytest
import rosbags  # noqa: F401  (dev installs it: a missing reference fails, never skips)

from fti_analysis.identify._log import MIN_SAMPLES, ContactLog, write_bag

WRENCH, POSE = "/ft_sensor/wrench", "/tool_pose"


def _log(n: int = 40, *, xd: bool = True, x_cmd: bool = True) -> ContactLog:
    """A contact-like log with every column, at irregular-looking float values."""
    rng = np.random.default_rng(7)
    t = np.arange(n) * 0.001 + 0.0123
    x = 1e-3 * np.tanh(40 * (t - t[0])) + 1e-6 * rng.standard_normal(n)
    f = 5000.0 * np.clip(x, 0, None) + 0.1 * rng.standard_normal(n)
    return ContactLog.from_arrays(
        t, f, x, xd=np.gradient(x, t) if xd else None, x_cmd=1.1 * x if x_cmd else None
    )


# --- the log itself -----------------------------------------------------------------
def test_from_arrays_holds_read_only_float_copies_and_reports_its_sampling():
    t = [0, 1, 2, 3, 4, 6]
    log = ContactLog.from_arrays(t, [1, 2, 3, 4, 5, 6], np.arange(6), source="bench")
    assert len(log) == 6 and log.dt == 1.0 and log.columns == ("t", "f", "x")
    assert log.t.dtype == float and log.xd is None and log.x_cmd is None
    with pytest.raises(ValueError):
        log.f[0] = 9.0
    with pytest.raises(AttributeError):
        log.source = "other"  # frozen
    assert "samples=6" in repr(log) and "'bench'" in repr(log)
    assert set(log.to_dict()) == {"t", "f", "x"}
    assert set(_log().to_dict()) == {"t", "f", "x", "xd", "x_cmd"}


def test_velocity_is_the_logged_xd_else_the_cubic_splines_derivative():
    t = np.array([0.0, 0.1, 0.25, 0.3, 0.5, 0.55, 0.8])
    log = ContactLog.from_arrays(t, np.ones(7), 2 * t**3 + 3 * t**2 + t)
    # the not-a-knot spline is exact on a cubic, also for uneven steps, ends included
    np.testing.assert_allclose(log.velocity(), 6 * t**2 + 6 * t + 1, rtol=1e-12)
    # a ringing at six samples a period: the spline's derivative within the docstring's
    # (wh)^4/180 (0.67 %, measured 0.76 % inside), central differences 17 % off
    w, n = 2 * np.pi / 6, 400
    tt = np.arange(n) * 1.0
    v = ContactLog.from_arrays(tt, np.ones(n), np.sin(w * tt)).velocity()
    err = np.max(np.abs(v - w * np.cos(w * tt))[50:-50]) / w
    assert 0.006 < err < 0.008
    xd = np.linspace(1, 2, 7)
    assert np.array_equal(ContactLog.from_arrays(t, np.ones(7), t, xd=xd).velocity(), xd)


def test_slice_keeps_the_closed_window_and_refuses_a_window_too_short():
    log = ContactLog.from_arrays(np.arange(10) * 0.5, np.arange(10), np.arange(10))
    part = log.slice(1.0, 3.0)
    assert np.array_equal(part.t, [1.0, 1.5, 2.0, 2.5, 3.0]) and "[1, 3] s" in part.source
    assert len(log.slice(t1=2.0)) == 5 and len(log.slice()) == 10
    with pytest.raises(ValueError, match=r"\[1, 2\] s holds 3 of the log's 10 samples"):
        log.slice(1.0, 2.0)
    with pytest.raises(ValueError, match="t0 must not exceed t1"):
        log.slice(3.0, 1.0)


@pytest.mark.parametrize(
    ("column", "bad", "match"),
    [
        ("f", np.nan, r"column 'f' is not finite at index 3 \(nan\)"),
        ("x", np.inf, r"column 'x' is not finite at index 3 \(inf\)"),
        ("xd", -np.inf, r"column 'xd' is not finite at index 3 \(-inf\)"),
        ("t", np.nan, r"column 't' is not finite at index 3"),
    ],
)
def test_a_nan_or_infinity_is_refused_naming_the_column_and_first_index(column, bad, match):
    cols = {c: np.arange(8.0) for c in ("t", "f", "x", "xd")}
    cols[column][3] = bad
    cols[column][5] = bad
    with pytest.raises(ValueError, match=match):
        ContactLog(**cols)


def test_time_that_does_not_increase_is_refused_naming_the_first_index():
    with pytest.raises(ValueError, match=r"t\[4\] = 3.0 does not follow t\[3\] = 3.0"):
        ContactLog.from_arrays([0, 1, 2, 3, 3, 5], np.ones(6), np.ones(6))
    with pytest.raises(ValueError, match=r"t\[2\] = 0.5 does not follow t\[1\] = 1.0"):
        ContactLog.from_arrays([0, 1, 0.5, 3, 4, 5], np.ones(6), np.ones(6))


def test_shape_length_count_and_type_errors_name_the_column():
    t = np.arange(6.0)
    with pytest.raises(ValueError, match="column 'x' has 5 samples but t has 6"):
        ContactLog.from_arrays(t, t, t[:5])
    with pytest.raises(ValueError, match=r"column 'f' must be 1-D .* shape \(2, 3\)"):
        ContactLog.from_arrays(t, t.reshape(2, 3), t)
    with pytest.raises(ValueError, match=f"at least {MIN_SAMPLES} samples, got 4"):
        ContactLog.from_arrays(t[:4], t[:4], t[:4])
    with pytest.raises(TypeError, match="column 'x_cmd'"):
        ContactLog.from_arrays(t, t, t, x_cmd=["a"] * 6)
    with pytest.raises(TypeError, match="column 'f' is required"):
        ContactLog(t, None, t)
    with pytest.raises(TypeError, match="source must be a string"):
        ContactLog(t, t, t, source=3)


# --- CSV ----------------------------------------------------------------------------
def test_csv_round_trip_is_exact_at_17_digits_and_equal_at_the_digits_written(tmp_path):
    log = _log()
    back = ContactLog.from_csv(log.to_csv(tmp_path / "full.csv"))
    assert back.columns == log.columns and back.source.startswith("CSV ")
    for c in log.columns:
        assert np.array_equal(getattr(back, c), getattr(log, c)), c
    short = ContactLog.from_csv(log.to_csv(tmp_path / "short.csv", digits=6))
    for c in log.columns:
        written = [float(f"{v:.6g}") for v in getattr(log, c)]
        assert np.array_equal(getattr(short, c), written), c


def test_csv_columns_are_mapped_and_the_axis_and_sensor_signs_applied(tmp_path):
    p = tmp_path / "robot.csv"
    rows = "\n".join(f"{0.01 * i},{-2.0 * i},{-0.001 * i},{1.5 * i},7" for i in range(6))
    p.write_text(f"# logged by the cell controller\n\ntime, fz ,z,fx,x_cmd\n{rows}\n")
    log = ContactLog.from_csv(p, {"t": "time", "f": "fz", "x": "z"}, axis_sign=-1)
    assert np.array_equal(log.f, 2.0 * np.arange(6)) and np.allclose(log.x, 0.001 * np.arange(6))
    assert np.array_equal(log.x_cmd, [-7.0] * 6)  # found under its own name, negated too
    reaction = ContactLog.from_csv(p, {"t": "time", "f": "fz", "x": "z"}, sign=-1)
    assert np.array_equal(reaction.f, 2.0 * np.arange(6))  # the reaction read as pressing
    assert np.array_equal(reaction.x, -0.001 * np.arange(6) * 1.0)


def test_csv_missing_and_unknown_columns_are_named_with_the_files_columns(tmp_path):
    p = tmp_path / "a.csv"
    p.write_text("time,force,pos\n" + "\n".join(f"{i},{i},{i}" for i in range(6)) + "\n")
    with pytest.raises(
        ValueError,
        match=r"column 't' is not in .*a.csv; its columns are: "
        r"'time', 'force', 'pos'",
    ):
        ContactLog.from_csv(p)
    with pytest.raises(ValueError, match=r"column 'xd' \(mapped to 'vel'\) is not in"):
        ContactLog.from_csv(p, {"t": "time", "f": "force", "x": "pos", "xd": "vel"})
    with pytest.raises(ValueError, match="columns has the unknown key 'fz'"):
        ContactLog.from_csv(p, {"fz": "force"})
    with pytest.raises(TypeError, match=r"columns\['t'\] must be a column name"):
        ContactLog.from_csv(p, {"t": 0})
    with pytest.raises(ValueError, match="axis_sign must be"):
        ContactLog.from_csv(p, {"t": "time", "f": "force", "x": "pos"}, axis_sign=2)


def test_csv_bad_cells_are_named_by_line_and_column(tmp_path):
    good = "\n".join(f"{i},{i},{i}" for i in range(2, 8))
    cases = {
        "t,f,x\n0,0,0\n1,abc,1\n": r"line 3, column 'f': 'abc' is not a number",
        "t,f,x\n0,0,0\n1,,1\n": r"line 3: column 'f' \(for 'f'\) is empty",
        "t,f,x\n0,0,0\n1,nan,1\n": r"line 3: column 'f' \(for 'f'\) is nan",
        "t,f,x\n0,0,0\n1,1\n": r"line 3: 2 fields, but the header has 3",
    }
    for i, (text, match) in enumerate(cases.items()):
        p = tmp_path / f"bad{i}.csv"
        p.write_text(text + good + "\n")
        with pytest.raises(ValueError, match=match):
            ContactLog.from_csv(p)
    p = tmp_path / "empty.csv"
    p.write_text("# nothing\n")
    with pytest.raises(ValueError, match="has no header row"):
        ContactLog.from_csv(p)
    p.write_text("t,f,x\n2,1,1\n1,1,1\n3,1,1\n4,1,1\n5,1,1\n")
    with pytest.raises(ValueError, match=r"t must be strictly increasing: t\[1\]"):
        ContactLog.from_csv(p)


# --- DataFrame ----------------------------------------------------------------------
def test_from_dataframe_without_pandas_raises_an_import_error_saying_so(monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # as if not installed
    with pytest.raises(ImportError, match=r"from_dataframe needs pandas.*from_arrays"):
        ContactLog.from_dataframe(object())
    with pytest.raises(ImportError, match="to_pandas needs pandas"):
        _log().to_pandas()


def test_from_dataframe_reads_columns_or_the_time_index_with_a_mapping():
    import pandas as pd  # the dev extra installs it
    log = _log()
    back = ContactLog.from_dataframe(log.to_pandas())  # t as the index
    for c in log.columns:
        assert np.array_equal(getattr(back, c), getattr(log, c)), c
    df = pd.DataFrame({"time": log.t, "Fz": -log.f, "z": -log.x})
    mapped = ContactLog.from_dataframe(df, {"t": "time", "f": "Fz", "x": "z"}, axis_sign=-1)
    assert np.array_equal(mapped.f, log.f) and np.array_equal(mapped.x, log.x)
    with pytest.raises(
        ValueError,
        match=r"column 't' is not in the DataFrame; its columns "
        r"are: 'time', 'Fz', 'z'",
    ):
        ContactLog.from_dataframe(df)
    df["Fz"] = df["Fz"].astype("Float64")
    df.loc[4, "Fz"] = pd.NA
    with pytest.raises(ValueError, match="column 'f' is not finite at index 4"):
        ContactLog.from_dataframe(df, {"t": "time", "f": "Fz", "x": "z"})
    with pytest.raises(TypeError, match="column 'z' .* must be numeric"):
        ContactLog.from_dataframe(df.assign(z="a"), {"t": "time", "f": "Fz", "x": "z"})
    with pytest.raises(TypeError, match="df must be a pandas DataFrame"):
        ContactLog.from_dataframe(log.to_dict())


# --- bags ---------------------------------------------------------------------------
def _typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def _raw_bag(path, streams):
    """A bag written message by message: ``{topic: (msgtype, [(record_ns, stamp_ns,
    values), ...])}`` with values the force or the position (a 3-tuple)."""
    from rosbags.rosbag2 import Writer

    ts = _typestore()
    T = ts.types
    version = getattr(Writer, "VERSION_LATEST", None)
    with Writer(path) if version is None else Writer(path, version=version) as w:
        for topic, (msgtype, rows) in streams.items():
            conn = w.add_connection(topic, msgtype, typestore=ts)
            for rec, stamp, v in rows:
                hdr = T["std_msgs/msg/Header"](
                    stamp=T["builtin_interfaces/msg/Time"](
                        sec=stamp // 10**9, nanosec=stamp % 10**9
                    ),
                    frame_id="world",
                )
                vec = T["geometry_msgs/msg/Vector3"](x=v[0], y=v[1], z=v[2])
                if msgtype.endswith("WrenchStamped"):
                    msg = T[msgtype](
                        header=hdr, wrench=T["geometry_msgs/msg/Wrench"](force=vec, torque=vec)
                    )
                else:
                    pose = T["geometry_msgs/msg/Pose"](
                        position=T["geometry_msgs/msg/Point"](x=v[0], y=v[1], z=v[2]),
                        orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                    )
                    msg = T[msgtype](header=hdr, pose=pose)
                w.write(conn, rec, ts.serialize_cdr(msg, msgtype))
    return path


_W, _P = "geometry_msgs/msg/WrenchStamped", "geometry_msgs/msg/PoseStamped"


def test_bag_round_trip_floats_exact_and_times_within_a_nanosecond(tmp_path):
    log = _log()
    bag = write_bag(tmp_path / "run", log)
    back = ContactLog.from_bag(bag, WRENCH, pose_topic=POSE, command_topic="/tool_pose_command")
    assert back.columns == ("t", "f", "x", "x_cmd")  # xd is not in a bag
    assert np.array_equal(back.f, log.f) and np.array_equal(back.x, log.x)
    assert np.array_equal(back.x_cmd, log.x_cmd)
    np.testing.assert_allclose(back.t, log.t, rtol=0, atol=1e-9)
    assert "dropped" not in back.source and WRENCH in back.source
    zeroed = ContactLog.from_bag(bag, WRENCH, pose_topic=POSE, zero_time=True)
    assert zeroed.t[0] == 0.0
    np.testing.assert_allclose(zeroed.t, log.t - log.t[0], rtol=0, atol=1e-9)


def test_bag_axis_force_axis_and_sign_invert_the_writing(tmp_path):
    log = _log(x_cmd=False)
    bag = write_bag(tmp_path / "down", log, axis=(0, 0, -1), force_axis=1, sign=1)
    back = ContactLog.from_bag(bag, WRENCH, pose_topic=POSE, axis=(0, 0, -1), force_axis=1, sign=1)
    assert np.array_equal(back.f, log.f) and np.array_equal(back.x, log.x)
    # the default reading (axis +z, the reaction convention) sees the opposite direction
    other = ContactLog.from_bag(bag, WRENCH, pose_topic=POSE, force_axis=1)
    assert np.array_equal(other.x, -log.x) and np.array_equal(other.f, -log.f)
    # a pressing force written the sensor's way: the reaction points against the axis
    from rosbags.highlevel import AnyReader

    with AnyReader([write_bag(tmp_path / "up", log)], default_typestore=_typestore()) as r:
        conn = next(c for c in r.connections if c.topic == WRENCH)
        _, _, raw = next(r.messages(connections=[conn]))
        assert r.deserialize(raw, conn.msgtype).wrench.force.z == -log.f[0]


def test_position_is_interpolated_onto_the_wrench_stamps_and_outside_samples_dropped(tmp_path):
    ms = 10**6
    wrench = [(k * ms, k * ms, (0.0, 0.0, -float(k))) for k in range(20)]
    pose = [(k * ms, k * ms, (0.0, 0.0, 0.5 * k)) for k in range(3, 18, 2)]  # 3, 5, .., 17 ms
    bag = _raw_bag(tmp_path / "b", {WRENCH: (_W, wrench), POSE: (_P, pose)})
    log = ContactLog.from_bag(bag, WRENCH, pose_topic=POSE)
    assert np.allclose(log.t, np.arange(3, 18) * 1e-3, rtol=0, atol=1e-15)
    assert np.array_equal(log.f, np.arange(3, 18))
    np.testing.assert_allclose(log.x, 0.5 * np.arange(3, 18), rtol=0, atol=1e-12)  # linear
    assert "5 of 20 wrench samples outside the position span dropped" in log.source
    short = _raw_bag(tmp_path / "c", {WRENCH: (_W, wrench), POSE: (_P, pose[:2])})
    with pytest.raises(ValueError, match="only 3 of the 20 wrench samples .* lie within"):
        ContactLog.from_bag(short, WRENCH, pose_topic=POSE)


def test_a_topic_not_in_the_bag_is_named_with_the_bags_topics_and_types(tmp_path):
    bag = write_bag(tmp_path / "run", _log())
    listing = (
        r"its topics are: /ft_sensor/wrench \(geometry_msgs/msg/WrenchStamped\), "
        r"/tool_pose \(geometry_msgs/msg/PoseStamped\), /tool_pose_command"
    )
    with pytest.raises(ValueError, match=r"wrench_topic '/wrench' is not in the bag .*" + listing):
        ContactLog.from_bag(bag, "/wrench", pose_topic=POSE)
    with pytest.raises(ValueError, match=r"pose_topic '/pose' is not in the bag"):
        ContactLog.from_bag(bag, WRENCH, pose_topic="/pose")
    with pytest.raises(ValueError, match=r"command_topic '/cmd' is not in the bag"):
        ContactLog.from_bag(bag, WRENCH, pose_topic=POSE, command_topic="/cmd")
    with pytest.raises(
        ValueError,
        match=r"wrench_topic '/tool_pose' carries geometry_msgs/msg/"
        r"PoseStamped, not geometry_msgs/msg/WrenchStamped",
    ):
        ContactLog.from_bag(bag, POSE, pose_topic=POSE)


def test_the_position_source_and_robot_arguments_are_checked(tmp_path):
    bag = write_bag(tmp_path / "run", _log())
    with pytest.raises(ValueError, match="exactly one of pose_topic .* and joint_topic"):
        ContactLog.from_bag(bag, WRENCH)
    with pytest.raises(ValueError, match="exactly one of pose_topic .* and joint_topic"):
        ContactLog.from_bag(bag, WRENCH, pose_topic=POSE, joint_topic="/joint_states")
    with pytest.raises(ValueError, match=r"joint_topic='/joint_states' needs robot"):
        ContactLog.from_bag(bag, WRENCH, joint_topic="/joint_states")
    with pytest.raises(ValueError, match="robot is used only with joint_topic"):
        ContactLog.from_bag(bag, WRENCH, pose_topic=POSE, robot=object())
    with pytest.raises(TypeError, match="robot must have a method fkine"):
        ContactLog.from_bag(bag, WRENCH, joint_topic="/joint_states", robot=object())
    with pytest.raises(ValueError, match="axis must be an index 0..2"):
        ContactLog.from_bag(bag, WRENCH, pose_topic=POSE, axis=3)
    with pytest.raises(ValueError, match="axis must be a nonzero 3-vector"):
        ContactLog.from_bag(bag, WRENCH, pose_topic=POSE, axis=(0, 0, 0))
    with pytest.raises(ValueError, match="stamps must be 'header' or 'bag'"):
        ContactLog.from_bag(bag, WRENCH, pose_topic=POSE, stamps="wall")
    with pytest.raises(FileNotFoundError, match="no bag at"):
        ContactLog.from_bag(tmp_path / "nothing", WRENCH, pose_topic=POSE)
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="is not a readable bag"):
        ContactLog.from_bag(tmp_path / "empty", WRENCH, pose_topic=POSE)


def test_stamps_that_do_not_increase_are_refused_naming_topic_and_message(tmp_path):
    ms = 10**6
    rows = [(k * ms, k * ms, (0.0, 0.0, -1.0)) for k in range(8)]
    late = rows[:4] + [(4 * ms, 2 * ms, (0.0, 0.0, -1.0))] + rows[5:]  # stamp goes back
    bag = _raw_bag(tmp_path / "b", {WRENCH: (_W, late), POSE: (_P, rows)})
    with pytest.raises(
        ValueError,
        match=r"wrench_topic '/ft_sensor/wrench': the header stamps "
        r"do not increase at message 4: 0.002000000 s after "
        r"0.003000000 s \(stamps='bag'",
    ):
        ContactLog.from_bag(bag, WRENCH, pose_topic=POSE)
    log = ContactLog.from_bag(bag, WRENCH, pose_topic=POSE, stamps="bag")  # recording times
    assert np.allclose(log.t, np.arange(8) * 1e-3, rtol=0, atol=1e-15)
    unstamped = [(rec, 0, v) for rec, _, v in rows]  # a publisher that leaves the stamp empty
    bag2 = _raw_bag(tmp_path / "c", {WRENCH: (_W, rows), POSE: (_P, unstamped)})
    with pytest.raises(
        ValueError,
        match=r"pose_topic '/tool_pose': the header stamps do not "
        r"increase at message 1",
    ):
        ContactLog.from_bag(bag2, WRENCH, pose_topic=POSE)


def test_a_nan_in_a_message_is_refused_naming_the_topic_and_message(tmp_path):
    ms = 10**6
    rows = [(k * ms, k * ms, (0.0, 0.0, -1.0)) for k in range(8)]
    bad = rows[:5] + [(5 * ms, 5 * ms, (0.0, 0.0, float("nan")))] + rows[6:]
    bag = _raw_bag(tmp_path / "b", {WRENCH: (_W, rows), POSE: (_P, bad)})
    with pytest.raises(
        ValueError,
        match=r"pose_topic '/tool_pose': message 5 \(t = 0.005 s\) "
        r"holds a NaN",
    ):
        ContactLog.from_bag(bag, WRENCH, pose_topic=POSE)


def test_write_bag_refuses_what_a_bag_cannot_hold(tmp_path):
    log = _log()
    with pytest.raises(TypeError, match="log must be a ContactLog"):
        write_bag(tmp_path / "a", log.to_dict())
    with pytest.raises(ValueError, match="pose_topic and wrench_topic are both '/same'"):
        write_bag(tmp_path / "a", log, "/same", "/same")
    (tmp_path / "there").mkdir()
    with pytest.raises(ValueError, match="exists already"):
        write_bag(tmp_path / "there", log)
    early = ContactLog.from_arrays(np.arange(6) - 1.0, np.ones(6), np.ones(6))
    with pytest.raises(ValueError, match=r"0 <= t < 2\*\*31 s; the log runs from -1.0"):
        write_bag(tmp_path / "b", early)
    close = ContactLog.from_arrays(np.arange(6) * 1e-10, np.ones(6), np.ones(6))
    with pytest.raises(ValueError, match=r"t\[0\] and t\[1\] round to the same nanosecond"):
        write_bag(tmp_path / "c", close)
    with pytest.raises(ValueError, match=r"joint_positions must have shape \(40, n\)"):
        write_bag(tmp_path / "d", log, joint_positions=np.zeros((39, 6)))
    with pytest.raises(ValueError, match="joint_names must name the 6 columns"):
        write_bag(tmp_path / "d", log, joint_positions=np.zeros((40, 6)), joint_names=["a"])


# --- joint states through a robot model ---------------------------------------------
@pytest.fixture(scope="module")
def puma():
    from fti_analysis.paper.puma560 import Q_NOMINAL6, nominal_arm6

    arm = nominal_arm6()
    n = 25
    s = np.linspace(0.0, 1.0, n)[:, None]
    q = np.asarray(Q_NOMINAL6) + 0.05 * np.sin(2 * np.pi * s * np.arange(1, 7))
    return arm, q


def _joint_log(arm, q, axis):
    x = np.array([arm.fkine(qk)[:3, 3] @ axis for qk in q])
    t = 0.5 + 0.002 * np.arange(len(q))
    return ContactLog.from_arrays(t, 10.0 + np.arange(len(q)), x)


def test_joint_states_through_a_serial_arm_give_its_fkine_position(tmp_path, puma):
    arm, q = puma
    axis = np.array([0.0, 0.0, -1.0])  # the PUMA presses down on the table
    direct = np.array([arm.fkine(qk)[:3, 3] @ axis for qk in q])
    log = _joint_log(arm, q, axis)
    names = [link.name for link in arm.links]
    perm = [3, 0, 5, 1, 4, 2]  # the bag lists the joints in another order, by name
    bag = write_bag(
        tmp_path / "by_name",
        log,
        pose_topic=None,
        joint_positions=q[:, perm],
        joint_names=[names[i] for i in perm],
        axis=axis,
    )
    back = ContactLog.from_bag(bag, WRENCH, joint_topic="/joint_states", robot=arm, axis=axis)
    assert np.array_equal(back.x, direct) and np.array_equal(back.f, log.f)
    assert "joints by name" in back.source
    # default names joint_1..joint_6 match none of the arm's: by order, six of six
    bag2 = write_bag(tmp_path / "by_order", log, pose_topic=None, joint_positions=q, axis=axis)
    back2 = ContactLog.from_bag(bag2, WRENCH, joint_topic="/joint_states", robot=arm, axis=axis)
    assert np.array_equal(back2.x, direct) and "joints by order" in back2.source
    # explicit names pick the robot's joints out of a message with more of them
    q7 = np.column_stack([q[:, perm], np.zeros(len(q))])
    bag3 = write_bag(
        tmp_path / "seven",
        log,
        pose_topic=None,
        joint_positions=q7,
        joint_names=[f"j{i}" for i in perm] + ["gripper"],
        axis=axis,
    )
    explicit = [f"j{i}" for i in range(6)]
    back3 = ContactLog.from_bag(
        bag3, WRENCH, joint_topic="/joint_states", robot=arm, joint_names=explicit, axis=axis
    )
    assert np.array_equal(back3.x, direct) and "joints by joint_names" in back3.source
    with pytest.raises(
        ValueError,
        match=r"has 7 positions named .*'gripper'.* the robot has 6 "
        r"joints named \['waist'",
    ):
        ContactLog.from_bag(bag3, WRENCH, joint_topic="/joint_states", robot=arm, axis=axis)
    with pytest.raises(ValueError, match=r"joint_names \['j9'\] are not among the names"):
        ContactLog.from_bag(
            bag3,
            WRENCH,
            joint_topic="/joint_states",
            robot=arm,
            axis=axis,
            joint_names=explicit[:5] + ["j9"],
        )
    with pytest.raises(ValueError, match="joint_names must name the robot's 6 joints"):
        ContactLog.from_bag(
            bag3, WRENCH, joint_topic="/joint_states", robot=arm, joint_names=explicit[:5]
        )


def test_a_robot_whose_fkine_gives_an_object_with_t_is_supported(tmp_path, puma):
    arm, q = puma
    # a stand-in for the Robotics Toolbox: fkine returns an SE3-like object with .t
    toolbox_like = types.SimpleNamespace(
        n=6, fkine=lambda qk: types.SimpleNamespace(t=arm.fkine(qk)[:3, 3])
    )
    log = _joint_log(arm, q, np.array([0.0, 0.0, 1.0]))
    bag = write_bag(tmp_path / "tb", log, pose_topic=None, joint_positions=q)
    back = ContactLog.from_bag(bag, WRENCH, joint_topic="/joint_states", robot=toolbox_like)
    assert np.array_equal(back.x, log.x)
    bad = types.SimpleNamespace(fkine=lambda qk: np.zeros(3))
    with pytest.raises(TypeError, match="must return a 4x4 homogeneous transform"):
        ContactLog.from_bag(bag, WRENCH, joint_topic="/joint_states", robot=bad)


def test_zero_time_keeps_the_resolution_of_wall_clock_stamps(tmp_path):
    epoch, us = 1_700_000_000 * 10**9, 10**3  # stamps near 1.7e9 s, 1 us apart
    rows = [(epoch + k * us, epoch + k * us, (0.0, 0.0, -1.0)) for k in range(8)]
    bag = _raw_bag(tmp_path / "wall", {WRENCH: (_W, rows), POSE: (_P, rows)})
    absolute = ContactLog.from_bag(bag, WRENCH, pose_topic=POSE)
    assert absolute.t[0] == 1.7e9  # a float there resolves about 0.24 us only
    zeroed = ContactLog.from_bag(bag, WRENCH, pose_topic=POSE, zero_time=True)
    np.testing.assert_allclose(zeroed.t, np.arange(8) * 1e-6, rtol=1e-12, atol=0)
    assert f"t from stamp {epoch} ns" in zeroed.source
