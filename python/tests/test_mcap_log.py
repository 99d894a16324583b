"""A run recorded by `cellctl experiment --record` is a valid MCAP file for the reference reader,
and every message decodes with Google's protobuf runtime from the descriptors stored in the file
(which is what the Foxglove app does)."""

import json
import subprocess
from collections import Counter

from mcap.reader import make_reader

from cellctl.log import Decoder, messages

CHANNELS = {
    "/wrench/raw": "cellctl.WrenchBatch",
    "/wrench/filtered": "cellctl.Wrench",
    "/setpoint": "cellctl.Setpoint",
    "/controller": "cellctl.Controller",
    "/tcp/commanded": "foxglove.PoseInFrame",
    "/tcp/measured": "foxglove.PoseInFrame",
    "/tcp/nominal": "foxglove.PoseInFrame",
    "/scheduler": "cellctl.Scheduler",
    "/events": "cellctl.Event",
    "/tf": "foxglove.FrameTransform",
    "/scene": "foxglove.SceneUpdate",
    "/scene/tf": "foxglove.FrameTransforms",
    "/scene/contact": "foxglove.SceneUpdate",
}


def record(cellctl_bin, path, controller="fuzzy-pi"):
    out = subprocess.run(
        [cellctl_bin, "experiment", "--scenario", "spring-contact", "--controller", controller,
         "--record", str(path), "--json"],
        check=True, capture_output=True, text=True,
    )
    return json.loads(out.stdout)


def test_channels_schemas_and_counts(cellctl_bin, workdir):
    log = workdir / "run.mcap"
    result = record(cellctl_bin, log)
    with open(log, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        topics = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        assert topics == CHANNELS
        decoders = {}
        for c in summary.channels.values():
            s = summary.schemas[c.schema_id]
            want = ("json", "jsonschema") if c.topic == "/events" else ("protobuf", "protobuf")
            assert (c.message_encoding, s.encoding) == want, c.topic
            decoders[c.id] = Decoder(s.name, s.encoding, s.data, c.message_encoding)
        counts = Counter()
        events = []
        raw = []
        for _, channel, message in reader.iter_messages():
            counts[channel.topic] += 1
            body = decoders[channel.id].decode(message.data)
            if channel.topic == "/wrench/raw":
                n = len(body["t_offset_ns"])
                assert 1 <= n <= 8 and message.log_time == body["t0_ns"]
                assert all(len(body[k]) == n for k in ("seq_offset", "fx", "fy", "fz", "mx", "my", "mz"))
                raw += [(body["t0_ns"] + dt, body["seq0"] + ds)
                        for dt, ds in zip(body["t_offset_ns"], body["seq_offset"])]
                continue
            if channel.topic == "/scene/contact":
                # The force arrow (this cell has no other scene): one entity at the TCP.
                (e,) = body["entities"]
                assert e["frame_id"] == "tcp" and e["timestamp"] is not None
                continue
            assert body["timestamp"] is not None, channel.topic
            if channel.topic == "/events":
                events.append(body["kind"])
            elif channel.topic == "/tf":
                assert (body["parent_frame_id"], body["child_frame_id"]) == ("base", "tcp")
            elif channel.topic.startswith("/tcp/"):
                q = body["pose"]["orientation"]
                assert abs(sum(q[k] ** 2 for k in "xyzw") - 1) < 1e-9 and body["frame_id"] == "base"
            elif channel.topic == "/setpoint":
                assert len(body["setpoint"]) == len(body["selection"]) == 6
    sim_s = result["sim_time_s"]
    # sensor at 8 kHz (in batches of 8, every sample once, in order), controller and commands at
    # 1 kHz
    assert abs(len(raw) - 8000 * sim_s) <= 2
    assert counts["/wrench/raw"] == -(-len(raw) // 8)
    assert all(b[1] == a[1] + 1 and b[0] > a[0] for a, b in zip(raw, raw[1:]))
    assert abs(counts["/wrench/filtered"] - 1000 * sim_s) <= 2
    assert counts["/tcp/measured"] == counts["/tf"] == counts["/tcp/commanded"]
    # the spring cell has no scene; the contact-force arrow comes every 20 ms
    assert counts["/scene"] == counts["/scene/tf"] == 0
    assert abs(counts["/scene/contact"] - 50 * sim_s) <= 2
    assert summary.statistics.message_count == sum(counts.values())
    assert events[0] == "vacuum" or "tare" in events
    assert "contact" in events and events[-1] == "end"


def test_python_reads_the_same_run_as_the_rust_reader(cellctl_bin, workdir):
    """cellctl.log.messages (decoded in Python from the file's schemas) and cellctl.log.read
    (decoded by the Rust core) give the same filtered wrench and correction."""
    import numpy as np
    from cellctl.log import read

    log = workdir / "run.mcap"
    record(cellctl_bin, log)
    native = read(log)
    wrench = [(t, [b["force"][k] for k in "xyz"] + [b["torque"][k] for k in "xyz"])
              for _, t, b in messages(log, topics=["/wrench/filtered"])]
    u = [b["u"] for _, _, b in messages(log, topics=["/controller"])]
    assert np.array_equal(np.array([t for t, _ in wrench]) * 1e-9, native["t"])
    assert np.array_equal(np.array([w for _, w in wrench]), native["wrench"])
    assert np.array_equal(np.array(u), native["correction"])


def test_same_command_twice_same_digest(cellctl_bin, workdir):
    a = record(cellctl_bin, workdir / "a.mcap", "pi")
    b = record(cellctl_bin, workdir / "b.mcap", "pi")
    assert a["digest"] == b["digest"]
    assert (workdir / "a.mcap").read_bytes() == (workdir / "b.mcap").read_bytes()


def _panels(node):
    if isinstance(node, str):
        return [node]
    return _panels(node["first"]) + _panels(node["second"])


def test_the_shipped_foxglove_layout_plots_what_a_run_records(cellctl_bin, workdir):
    """examples/foxglove/cellctl.json: every panel placed is configured, and every message path it
    plots names a topic and a field that a recorded run has (decoded here from the run's schemas)."""
    import re
    from pathlib import Path

    layout = json.loads((Path(__file__).resolve().parents[2] / "examples/foxglove/cellctl.json").read_text())
    placed = _panels(layout["layout"])
    assert sorted(placed) == sorted(layout["configById"])
    log = workdir / "run.mcap"
    record(cellctl_bin, log)
    first = {}
    for topic, _, body in messages(log):
        first.setdefault(topic, body)
    paths = [p["value"] for c in layout["configById"].values() for p in c.get("paths", [])]
    assert paths
    for path in paths:
        topic, _, field = path.partition(".")
        assert topic in first, path
        value = first[topic]
        for part in re.findall(r"[A-Za-z_]+|\[\d+\]", field):
            value = value[int(part[1:-1])] if part.startswith("[") else value[part]
        assert isinstance(value, (int, float, str)), path
