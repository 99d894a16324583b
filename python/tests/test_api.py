"""The Python API: controllers, surfaces, experiments, sweeps, planning, logs, errors."""

import json
import os
import subprocess
import time

import numpy as np
import pytest

import cellctl
from cellctl import cad, fuzzy, log, sim

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CELL = os.path.join(ROOT, "examples", "cell", "cell.toml")


@pytest.mark.parametrize("rules", ["table1", "macvicar-whelan"])
@pytest.mark.parametrize("defuzz", ["singleton", "centroid"])
def test_fuzzy_run_equals_stepping(rules, defuzz):
    e = 8.0 * np.sin(np.linspace(0, 20, 2000)) + np.linspace(-3, 3, 2000)
    a = fuzzy.FuzzyPI(0.05, 0.1, 0.3, rules=rules, defuzz=defuzz, du_limit=0.2, u_limit=5.0)
    b = fuzzy.FuzzyPI(0.05, 0.1, 0.3, rules=rules, defuzz=defuzz, du_limit=0.2, u_limit=5.0)
    u_run = a.run(e)
    u_step = np.array([b.step(x) for x in e])
    assert np.array_equal(u_run, u_step)
    assert np.all(np.abs(u_run) <= 5.0)
    assert a.output == b.output == u_run[-1]
    a.reset()
    assert a.output == 0.0


def test_pi_run_equals_stepping_and_limits_hold():
    e = np.random.default_rng(1).normal(0, 10, 5000)
    a, b = fuzzy.PI(0.01, 0.002, 0.05, 2.0), fuzzy.PI(0.01, 0.002, 0.05, 2.0)
    assert np.array_equal(a.run(e), np.array([b.step(x) for x in e]))


def test_surface_matches_the_cli(cellctl_bin):
    e, de, du = fuzzy.surface(grid=11, rules="macvicar-whelan", defuzz="centroid")
    assert e.shape == (11,) and de.shape == (11,) and du.shape == (11, 11)
    assert np.allclose(du, -du[::-1, ::-1])  # odd symmetry
    out = subprocess.run([cellctl_bin, "fuzzy", "surface", "--grid", "11", "--rules", "macvicar-whelan",
                          "--defuzz", "centroid"], check=True, capture_output=True, text=True).stdout
    rows = np.array([[float(x) for x in line.split(",")] for line in out.splitlines()[1:]])
    assert np.array_equal(rows[:, 2].reshape(11, 11), du)


def test_experiment_equals_the_cli_json(cellctl_bin):
    r = sim.experiment("spring-contact", "pi", seed=3)
    out = subprocess.run([cellctl_bin, "experiment", "--scenario", "spring-contact", "--controller", "pi",
                          "--seed", "3", "--json"], check=True, capture_output=True, text=True).stdout
    cli = json.loads(out)
    assert r.digest == cli["digest"]
    for k, v in r.metrics().items():
        assert cli[k] == v, k
    assert r.t.shape[0] == r.wrench.shape[0] == r.correction.shape[0]
    assert r.wrench.shape[1] == 6 and r.setpoint[2] == 5.0


def test_gains_reach_the_controller():
    # With the gain schedule (the default) the loop sets K_X from K_I, so a lower K_I changes the
    # run but not its speed; with fixed gains a lower K_I settles more slowly.
    a = sim.experiment("spring-contact", "fuzzy-pi")
    b = sim.experiment("spring-contact", "fuzzy-pi", ki=0.02)
    assert a.digest != b.digest
    fixed = "[adapt]\nenabled = false\n"
    c = sim.experiment("spring-contact", "fuzzy-pi", config=fixed)
    d = sim.experiment("spring-contact", "fuzzy-pi", ki=0.02, config=fixed)
    assert c.digest != a.digest
    assert d.settling_time_s is None or d.settling_time_s > c.settling_time_s


def test_bad_arguments_raise_value_error():
    with pytest.raises(ValueError, match="rules"):
        fuzzy.FuzzyPI(0.1, 0.1, 0.1, rules="table2")
    with pytest.raises(ValueError, match="kp"):
        fuzzy.FuzzyPI(float("nan"), 0.1, 0.1)
    with pytest.raises(ValueError):
        fuzzy.FuzzyPI(0.1, 0.1, 0.1).step(float("inf"))
    with pytest.raises(ValueError, match="stiffness"):
        sim.experiment("hammer", stiffness=-1.0)
    with pytest.raises(ValueError, match="scenario"):
        sim.experiment("anvil")
    with pytest.raises(ValueError, match="grid"):
        fuzzy.surface(grid=1)


def test_other_errors_are_cellctl_errors(tmp_path):
    with pytest.raises(cellctl.PlanError, match="nonexistent"):
        cad.plan(tmp_path / "nonexistent.toml")
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file")
    with pytest.raises(cellctl.LogError, match="junk.mcap"):
        log.read(junk)
    assert issubclass(cellctl.PlanError, cellctl.Error) and issubclass(cellctl.SimError, cellctl.Error)


def test_sweep_is_parallel_and_in_order():
    if (os.cpu_count() or 1) < 2:
        pytest.skip("needs two cores")
    specs = [{"scenario": "spring-contact", "controller": "pi", "seed": s} for s in range(100)]
    t0 = time.perf_counter()
    par = sim.sweep(specs)
    t_par = time.perf_counter() - t0
    t0 = time.perf_counter()
    seq = [sim.experiment("spring-contact", "pi", seed=s) for s in range(100)]
    t_seq = time.perf_counter() - t0
    assert [r.digest for r in par] == [r.digest for r in seq]
    assert t_par < 0.85 * t_seq, (t_par, t_seq)


def test_plan_of_the_example_cell():
    p = cad.plan(CELL, rate_hz=50)
    assert [x["name"] for x in p.parts] == ["cup1", "cup2", "cup3", "cup4"]
    assert p.moves.shape == (26, 6)
    job = p.to_jbi()
    assert job.startswith("/JOB\r\n") and job.endswith("END\r\n")
    t, tcp, q, vac = p.trajectory()
    assert t.shape[0] == tcp.shape[0] == q.shape[0] == vac.shape[0]
    assert abs(t[-1] - p.cycle_time_s) < 1e-9 and vac.any()


def test_hp6_ik_inverts_fk():
    q = [0.3, 0.2, -0.4, 0.5, 0.7, -1.0]
    pos, quat = cad.hp6_fk(q)
    back = cad.hp6_ik(pos, quat, seed=q)
    assert np.allclose(back, q, atol=1e-7)
    with pytest.raises(cellctl.PlanError, match="unreachable"):
        cad.hp6_ik([3.0, 0.0, 0.5], quat)


def test_log_read_gives_the_runs_arrays(cellctl_bin, tmp_path):
    path = tmp_path / "run.mcap"
    subprocess.run([cellctl_bin, "experiment", "--scenario", "spring-contact", "--record", str(path)],
                   check=True, capture_output=True)
    got = log.read(path)
    live = sim.experiment("spring-contact", "fuzzy-pi")
    assert np.array_equal(got["t"], live.t)
    assert np.array_equal(got["wrench"], live.wrench)
    assert got["contact_time_s"] is not None and got["faults"] == []


def test_log_read_reads_a_cut_log_up_to_its_last_complete_chunk(cellctl_bin, tmp_path):
    path = tmp_path / "run.mcap"
    subprocess.run([cellctl_bin, "experiment", "--scenario", "hammer", "--record", str(path)],
                   check=True, capture_output=True)
    whole = log.read(path)
    assert whole["damage"] is None
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    got = log.read(cut)
    assert "cut short" in got["damage"] and "cut.mcap" in got["damage"]
    n = len(got["t"])
    assert 0 < n < len(whole["t"])
    assert np.array_equal(got["t"], whole["t"][:n])
    assert np.array_equal(got["wrench"], whole["wrench"][:n])