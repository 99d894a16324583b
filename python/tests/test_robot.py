"""cellctl.robot: the HSES client against the emulated controller, from Python."""

import os

import pytest

import cellctl
from cellctl import cad, robot

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CELL = os.path.join(ROOT, "examples", "cell", "cell.toml")


def test_variables_moves_and_refusals():
    with robot.Emulator(robot="point") as emu:
        c = emu.client()
        s = c.status()
        assert s["mode"] == "play" and s["remote"] and not s["servo_on"]
        c.write_var("D5", -123)
        assert c.read_var("D5") == -123
        c.write_var("R1", 1.5)
        assert c.read_var("R1") == 1.5
        c.write_var("S2", "HELLO")
        assert c.read_var("S2") == "HELLO"
        assert c.read_var("D5", count=2) == [-123, 0]
        with pytest.raises(cellctl.RobotError, match="0x2070"):
            c.move_cartesian([430, 0, 300, 180, 0, 0])
        c.servo(True)
        c.move_cartesian([430, 0, 300, 180, 0, 0], speed_mm_s=200)
        assert c.position()["xyz_mm"] == [430.0, 0.0, 300.0]
        with pytest.raises(ValueError):
            c.write_var("Q1", 1)
        with pytest.raises(ValueError):
            c.write_var("B1", 300)


def test_a_planned_job_uploads_and_runs_on_the_hp6():
    plan = cad.plan(CELL)
    text = plan.to_jbi()
    name = text.split("\r\n")[1].split()[1] + ".JBI"
    with robot.Emulator(robot="hp6", servo_on=True, time_scale=20) as emu:
        c = emu.client()
        c.upload(name, text.encode())
        assert c.files() == [name]
        assert c.download(name) == text.encode()
        before = c.position()["pulses"]
        c.start(name, wait=True, timeout_s=60)
        assert c.position()["pulses"] != before
        assert c.alarms() == []
        c.delete(name)
        with pytest.raises(cellctl.RobotError, match="0xe2b3"):
            c.delete(name)


def test_reads_survive_lost_and_duplicated_replies():
    with robot.Emulator(drop_pct=20, duplicate_pct=20, seed=3) as emu:
        c = emu.client(timeout_ms=100, retries=8)
        for _ in range(40):
            assert c.status()["remote"]
        st = c.stats()
        assert st["retries"] > 0 and st["stale"] > 0


def test_the_wrench_controller_pushes_towards_the_setpoint_on_the_selected_axis():
    from cellctl import fuzzy

    with open(os.path.join(ROOT, "examples", "tuned.toml")) as f:
        tuned = f.read()
    for kind in ("fuzzy-pi", "pi"):
        w = fuzzy.WrenchController(tuned, controller=kind)
        c = w.step([0.0, 0.0, 0.0, 0.0, 0.0, 0.0])  # no contact force, setpoint Fz = 5 N
        assert c[2] > 0 and c[0] == c[1] == c[3] == c[4] == c[5] == 0, (kind, c)
        for _ in range(50):
            c2 = w.step([3.0, 0.0, 9.0, 0.2, 0.0, 0.0])  # too much force: back off
        assert c2[2] < c[2] and c2[0] == 0
        w.reset()
        assert w.step([0.0] * 6)[2] == c[2]
    with pytest.raises(ValueError):
        fuzzy.WrenchController("[controller]\nno_such_field = 1\n")


def test_the_ethernet_server_client_drives_the_same_controller():
    with robot.Emulator(protocol="both", time_scale=20) as emu:
        es = emu.es_client()
        h = emu.client()
        assert es.status()["servo_on"] is False
        es.servo(True)
        assert h.status()["servo_on"] is True  # one controller behind both protocols
        es.move_to([420, 10, 250, 180, 0, 0], speed=200)
        p = es.position()
        assert p["xyz_mm"] == pytest.approx([420, 10, 250], abs=1e-3)
        es.write_d(7, 99)
        assert h.read_var("D7", 1) == 99
        with pytest.raises(cellctl.RobotError, match="4040"):
            es.start("NOSUCHJ")
