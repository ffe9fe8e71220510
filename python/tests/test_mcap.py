"""`flextraj export --mcap`: the file read back with the `mcap` and `mcap-ros2-support` packages.

Every sample of trajectory.csv and simulation.csv must come back (angles to 1e-12), with the
ROS 2 schemas (ros2msg, CDR), stamped at the control rate, the robot description first.
"""

import csv
import math
import tomllib

import pytest
from conftest import cli_error
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

# A fast time law (about 11 s of motion) keeps the files small.
FAST_ETA = "0.16,0.063,0.025,352"


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: [float(r[i]) for r in body] for i, name in enumerate(header)}


def read_mcap(path):
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        header = reader.get_header()
        messages = {}
        order = []
        for schema, channel, message, decoded in reader.iter_decoded_messages(
            log_time_order=False
        ):
            messages.setdefault(channel.topic, []).append((message, decoded))
            order.append(channel.topic)
    return header, summary, messages, order


def joint_columns(table, prefix, n):
    return [table[f"{prefix}_{i + 1}"] for i in range(n)]


EXPECTED = {
    "/robot_description": "std_msgs/msg/String",
    "/tf_static": "tf2_msgs/msg/TFMessage",
    "/tf": "tf2_msgs/msg/TFMessage",
    "/joint_states": "sensor_msgs/msg/JointState",
    "/motor_states": "sensor_msgs/msg/JointState",
}


def check_schemas(header, summary, topics):
    assert header.profile == "ros2"
    found = {}
    for channel in summary.channels.values():
        schema = summary.schemas[channel.schema_id]
        assert schema.encoding == "ros2msg", channel.topic
        assert channel.message_encoding == "cdr", channel.topic
        found[channel.topic] = schema.name
    assert found == topics
    joint_state = next(
        s for s in summary.schemas.values() if s.name == "sensor_msgs/msg/JointState"
    )
    text = joint_state.data.decode()
    for line in ["std_msgs/Header header", "string[] name", "float64[] position",
                 "float64[] velocity", "float64[] effort", "MSG: std_msgs/Header",
                 "MSG: builtin_interfaces/Time", "int32 sec", "uint32 nanosec"]:
        assert line in text, line


def check_stamps(messages, rate, count):
    assert len(messages) == count
    period_ns = 1e9 / rate
    for k, (message, decoded) in enumerate(messages):
        expected = round(k * period_ns)
        assert abs(message.log_time - expected) <= 1, (k, message.log_time)
        headers = [t.header for t in decoded.transforms] if hasattr(decoded, "transforms") \
            else [decoded.header]
        for h in headers:
            assert h.stamp.sec * 1_000_000_000 + h.stamp.nanosec == message.log_time


def check_joint_states(messages, names, columns, field, tolerance):
    for k, (_, decoded) in enumerate(messages):
        assert list(decoded.name) == names
        values = getattr(decoded, field)
        for i, column in enumerate(columns):
            assert abs(values[i] - column[k]) <= tolerance, (field, k, i)


@pytest.fixture(scope="module")
def folders(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("mcap")
    cli("plan", "--eta", FAST_ETA, "--out", out / "plan")
    cli("simulate", "--plan", out / "plan", "--settle", "0.5", "--out", out / "sim")
    cli("plan", "--base", "controlled", "--eta", FAST_ETA, "--out", out / "controlled")
    return out


def test_a_simulate_folder_comes_back_sample_for_sample(cli, folders):
    file = folders / "sim.mcap"
    cli("export", folders / "sim", "--mcap", file)
    header, summary, messages, order = read_mcap(file)
    check_schemas(header, summary,
                  {**EXPECTED, "/simulated/joint_states": "sensor_msgs/msg/JointState"})
    assert order[0] == "/robot_description"
    urdf = messages["/robot_description"][0][1].data
    assert urdf.startswith("<?xml") and "<robot" in urdf and "left_w2" in urdf

    plan = read_csv(folders / "plan" / "trajectory.csv")
    n = sum(1 for name in plan if name.startswith("qd_"))
    rate = 400.0
    names = list(messages["/joint_states"][0][1].name)
    assert len(names) == n
    samples = len(plan["t"])
    for topic in ["/tf", "/joint_states", "/motor_states"]:
        check_stamps(messages[topic], rate, samples)
    check_joint_states(messages["/joint_states"], names, joint_columns(plan, "q", n),
                       "position", 1e-12)
    check_joint_states(messages["/joint_states"], names, joint_columns(plan, "qd", n),
                       "velocity", 1e-12)
    check_joint_states(messages["/joint_states"], names, joint_columns(plan, "tau_m", n),
                       "effort", 1e-12)
    # q_m / N on the link side, N from the folder's scenario.
    with open(folders / "plan" / "scenario.toml", "rb") as f:
        gear = tomllib.load(f)["drives"]["gear_ratio"]
    gear = gear if isinstance(gear, list) else [gear] * n
    q_m = [[x / g for x in c] for c, g in zip(joint_columns(plan, "q_m", n), gear)]
    check_joint_states(messages["/motor_states"], names, q_m, "position", 1e-12)

    sim = read_csv(folders / "sim" / "simulation.csv")
    check_stamps(messages["/simulated/joint_states"], rate, len(sim["t"]))
    check_joint_states(messages["/simulated/joint_states"], names, joint_columns(sim, "q", n),
                       "position", 1e-12)

    # The frames: a free base moves; each joint's frame turns about its axis by q.
    tf = messages["/tf"]
    first = {t.child_frame_id: t for t in tf[0][1].transforms}
    last = {t.child_frame_id: t for t in tf[-1][1].transforms}
    assert first["base"].header.frame_id == "world"
    moved = [getattr(last["base"].transform.translation, a)
             - getattr(first["base"].transform.translation, a) for a in "xyz"]
    assert math.hypot(*moved) > 1e-4
    statics = {t.child_frame_id: t.header.frame_id
               for t in messages["/tf_static"][0][1].transforms}
    assert statics["left_arm_mount"] == "base" and "payload" in statics
    # The simulated base pose and the exported one (the plan's rigid zero-momentum motion)
    # agree to 1e-5 m and 1e-5 of the attitude over a travel of about 0.16 m: the simulated
    # elastic system is not the rigid one (it differs by 3e-7 m here).
    for k in [0, len(tf) // 2, len(tf) - 1]:
        base = {t.child_frame_id: t for t in tf[k][1].transforms}["base"].transform
        p = [base.translation.x, base.translation.y, base.translation.z]
        q = [base.rotation.w, base.rotation.x, base.rotation.y, base.rotation.z]
        ps = [sim[c][k] for c in ["base_x", "base_y", "base_z"]]
        qs = [sim[c][k] for c in ["base_qw", "base_qx", "base_qy", "base_qz"]]
        assert max(abs(a - b) for a, b in zip(p, ps)) < 1e-5, (k, p, ps)
        assert max(abs(a - b) for a, b in zip(q, qs)) < 1e-5, (k, q, qs)


def test_a_controlled_plan_has_its_base_wrench(cli, folders):
    file = folders / "controlled.mcap"
    cli("export", folders / "controlled", "--mcap", file)
    header, summary, messages, _ = read_mcap(file)
    check_schemas(header, summary,
                  {**EXPECTED, "/base_wrench": "geometry_msgs/msg/WrenchStamped"})
    plan = read_csv(folders / "controlled" / "trajectory.csv")
    wrench = messages["/base_wrench"]
    check_stamps(wrench, 400.0, len(plan["t"]))
    for k, (_, decoded) in enumerate(wrench):
        w = decoded.wrench
        got = [w.torque.x, w.torque.y, w.torque.z, w.force.x, w.force.y, w.force.z]
        for i in range(6):
            assert got[i] == plan[f"f_b_{i + 1}"][k]
        assert decoded.header.frame_id == "base"


def test_bad_folders_and_files_are_refused(cli, folders, tmp_path):

    msg = cli_error(cli("export", tmp_path / "none", "--mcap", tmp_path / "x.mcap", check=False))
    assert "does not exist" in msg
    msg = cli_error(cli("export", tmp_path, "--mcap", tmp_path / "x.mcap", check=False))
    assert "expected a folder written by flextraj plan, optimize or simulate" in msg
    msg = cli_error(cli("export", folders / "plan", "--mcap", tmp_path / "no" / "x.mcap",
                        check=False))
    assert "cannot write" in msg and "x.mcap" in msg
    assert not (tmp_path / "no").exists()
