"""A run recorded by `cellctl experiment --record` is a valid MCAP file for the reference reader."""

import json
import subprocess
from collections import Counter

from mcap.reader import make_reader

CHANNELS = {
    "/wrench/raw": "cellctl.Wrench",
    "/wrench/filtered": "cellctl.Wrench",
    "/setpoint": "cellctl.Setpoint",
    "/controller": "cellctl.Controller",
    "/tcp/commanded": "foxglove.PoseInFrame",
    "/tcp/measured": "foxglove.PoseInFrame",
    "/tcp/nominal": "foxglove.PoseInFrame",
    "/scheduler": "cellctl.Scheduler",
    "/events": "cellctl.Event",
    "/tf": "foxglove.FrameTransform",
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
        for c in summary.channels.values():
            assert c.message_encoding == "json"
            assert summary.schemas[c.schema_id].encoding == "jsonschema"
        counts = Counter()
        events = []
        for schema, channel, message in reader.iter_messages():
            counts[channel.topic] += 1
            body = json.loads(message.data)
            assert "timestamp" in body
            if channel.topic == "/events":
                events.append(body["kind"])
    sim_s = result["sim_time_s"]
    # sensor at 8 kHz, controller and commands at 1 kHz
    assert abs(counts["/wrench/raw"] - 8000 * sim_s) <= 2
    assert abs(counts["/wrench/filtered"] - 1000 * sim_s) <= 2
    assert counts["/tcp/measured"] == counts["/tf"] == counts["/tcp/commanded"]
    assert summary.statistics.message_count == sum(counts.values())
    assert events[0] == "vacuum" or "tare" in events
    assert "contact" in events and events[-1] == "end"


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
    plots names a topic and a field that a recorded run has (decoded here from the run's JSON)."""
    import re
    from pathlib import Path

    layout = json.loads((Path(__file__).resolve().parents[2] / "examples/foxglove/cellctl.json").read_text())
    placed = _panels(layout["layout"])
    assert sorted(placed) == sorted(layout["configById"])
    log = workdir / "run.mcap"
    record(cellctl_bin, log)
    first = {}
    with open(log, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages():
            first.setdefault(channel.topic, json.loads(message.data))
    paths = [p["value"] for c in layout["configById"].values() for p in c.get("paths", [])]
    assert paths
    for path in paths:
        topic, _, field = path.partition(".")
        assert topic in first, path
        value = first[topic]
        for part in re.findall(r"[A-Za-z_]+|\[\d+\]", field):
            value = value[int(part[1:-1])] if part.startswith("[") else value[part]
        assert isinstance(value, (int, float, str)), path
