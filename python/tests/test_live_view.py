"""`--live-view`: a run served on Foxglove's WebSocket protocol while it goes, checked with a
minimal client written here on the `websockets` package (PyPI) from the protocol's description:
the `foxglove.sdk.v1` subprotocol, `serverInfo` and `advertise` as JSON text, `subscribe` from the
client, message data as binary frames (opcode 1, u32 subscription id, u64 log time, payload)."""

import asyncio
import json
import socket
import struct
import subprocess
import time

import websockets

from cellctl.log import Decoder

from test_mcap_log import CHANNELS


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


async def watch(port, topics=("/wrench/filtered", "/events"), deadline_s=60.0):
    end = time.monotonic() + deadline_s
    while True:
        try:
            ws = await websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"],
                                          max_size=None)
            break
        except OSError:
            # The server is not up yet (this host stalls at times: a generous deadline).
            assert time.monotonic() < end, "the live view never listened"
            await asyncio.sleep(0.05)
    async with ws:
        assert ws.subprotocol == "foxglove.sdk.v1"
        info = json.loads(await ws.recv())
        assert info["op"] == "serverInfo" and info["name"] == "cellctl"
        adv = json.loads(await ws.recv())
        assert adv["op"] == "advertise"
        channels = {c["topic"]: c for c in adv["channels"]}
        subs = {i + 1: t for i, t in enumerate(topics)}
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": i, "channelId": channels[t]["id"]} for i, t in subs.items()]}))
        got = {t: [] for t in subs.values()}
        # Decoded from the advertised schemas (protobuf descriptors arrive base64-encoded).
        decoders = {i: Decoder(channels[t]["schemaName"], channels[t]["schemaEncoding"],
                               channels[t]["schema"], channels[t]["encoding"],
                               base64_schema=channels[t]["schemaEncoding"] == "protobuf")
                    for i, t in subs.items()}
        try:
            async for m in ws:
                if isinstance(m, bytes) and m[0] == 1:
                    sub, log_time = struct.unpack_from("<IQ", m, 1)
                    got[subs[sub]].append((log_time, decoders[sub].decode(m[13:])))
        except websockets.ConnectionClosed:
            pass
    return channels, got


def test_a_run_is_served_live_to_a_foxglove_client(cellctl_bin):
    port = free_port()
    args = [cellctl_bin, "experiment", "--scenario", "spring-contact", "--json"]
    proc = subprocess.Popen(args + ["--live-view", f"127.0.0.1:{port}", "--live-view-wait-s", "60"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        channels, got = asyncio.run(watch(port))
        out, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    assert f"ws://127.0.0.1:{port}" in err
    # The recorder's channels, with their schemas, as the MCAP log has them.
    assert {t: c["schemaName"] for t, c in channels.items()} == CHANNELS
    for t, c in channels.items():
        want = ("json", "jsonschema") if t == "/events" else ("protobuf", "protobuf")
        assert (c["encoding"], c["schemaEncoding"]) == want, t
    # The subscribed channels arrived from the start of the run (the run waited for the client).
    force = got["/wrench/filtered"]
    result = json.loads(out)
    assert len(force) > 0.9 * 1000 * result["sim_time_s"]
    assert force[0][0] == 0 and all(a[0] < b[0] for a, b in zip(force, force[1:]))
    assert set(force[-1][1]["force"]) == {"x", "y", "z"}
    kinds = [e["kind"] for _, e in got["/events"]]
    assert "contact" in kinds and kinds[-1] == "end"
    # Serving it changes nothing in the run.
    plain = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
    assert plain["digest"] == result["digest"]


def test_a_simulated_run_serves_its_scene_live(cellctl_bin):
    port = free_port()
    args = [cellctl_bin, "experiment", "--scenario", "hammer", "--json",
            "--live-view", f"127.0.0.1:{port}", "--live-view-wait-s", "60"]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _, got = asyncio.run(watch(port, ("/scene", "/scene/tf", "/scene/contact")))
        out, err = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    sim_s = json.loads(out)["sim_time_s"]
    # The cell at the start (the run waited for the client), then again every second for an app
    # that joins later; its bodies' frames and the force arrow at 50 Hz, less what a stalled
    # host's queues dropped.
    scenes = got["/scene"]
    assert scenes[0][0] == 0 and len(scenes) >= int(sim_s) - 1
    ids = {e["id"] for e in scenes[0][1]["entities"]}
    assert ids == {"body/table", "body/gripper", "body/cup1", "body/tray", "body/hammer"}
    frames = got["/scene/tf"]
    assert len(frames) > 0.5 * 50 * sim_s
    assert {t["child_frame_id"] for t in frames[-1][1]["transforms"]} == {"base"} | ids
    assert len(got["/scene/contact"]) > 0.5 * 50 * sim_s
