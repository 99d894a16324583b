"""cellctl.study: Monte Carlo over the contact cell's uncertainties on threads and on Ray.

The real trials here are shortened (a 0.3 s hold instead of 2 s) so that a handful of them run in
seconds; every simulated run is deterministic, so equal rows (digests included) mean the same runs.
"""

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from cellctl.study import Study, tune, wilson
from cellctl.study.core import VOLATILE
from cellctl.study.store import StudyDirError

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "study" / "contact.toml"

SMALL = """
[study]
name = "small"
seed = 11
trials = 6

[base]
controller = "fuzzy-pi"
"config.contact.hold_s" = 0.3

[inputs]
cad_error_mm = { uniform = [0.0, 12.0] }
stiffness_n_per_m = { loguniform = [1e3, 1e6] }
link = { choice = ["stream-1khz", "hses-step"] }
delay_scale = { normal = [1.0, 0.3], min = 0.5 }
sensor_noise_n = { uniform = [0.01, 0.05] }

[settings]
"config.approach.uncertainty_mm" = { uniform = [4.0, 12.0] }
"""


def _spec(tmp_path, text=SMALL, name="small.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _stable(rows):
    """Rows without wall times, lists as lists (Parquet gives them back as lists too)."""
    return [{k: v for k, v in r.items() if k not in VOLATILE} for r in rows]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The small study run once on two threads, uninterrupted."""
    d = tmp_path_factory.mktemp("study")
    study = Study.from_toml(_spec(d))
    return study.run(6, backend="threads", workers=2, progress=False)


def test_trials_draw_their_inputs_from_the_seed_alone():
    s = Study(inputs={"cad_error_mm": {"uniform": [0, 10]}, "link": {"choice": ["stream-1khz", "rt-4ms"]}}, seed=3)
    a = [s.trial_inputs(i) for i in range(50)]
    # Another study object, trials asked for in another order: the same draws.
    t = Study(inputs={"link": {"choice": ["stream-1khz", "rt-4ms"]}, "cad_error_mm": {"uniform": [0, 10]}}, seed=3)
    b = [t.trial_inputs(i) for i in reversed(range(50))][::-1]
    assert a == b
    # Adding an input leaves the others' draws alone.
    u = Study(inputs={"cad_error_mm": {"uniform": [0, 10]}, "link": {"choice": ["stream-1khz", "rt-4ms"]},
                      "sensor_noise_n": {"uniform": [0.01, 0.05]}}, seed=3)
    assert [{k: v for k, v in u.trial_inputs(i).items() if k != "sensor_noise_n"} for i in range(50)] == a
    assert all(0 <= x["cad_error_mm"] <= 10 for x in a)
    assert {x["link"] for x in a} == {"stream-1khz", "rt-4ms"}
    assert len({x["seed"] for x in a}) == 50
    # Another seed, other draws.
    assert Study(inputs={"cad_error_mm": {"uniform": [0, 10]}}, seed=4).trial_inputs(0)["cad_error_mm"] != a[0]["cad_error_mm"]


def test_a_bad_study_is_refused_with_the_name_at_fault(tmp_path):
    with pytest.raises(ValueError, match="unknown trial input.*cad_eror_mm"):
        Study(inputs={"cad_eror_mm": {"uniform": [0, 1]}})
    with pytest.raises(ValueError, match="inputs.stiffness_n_per_m.*loguniform"):
        Study(inputs={"stiffness_n_per_m": {"loguniform": [0, 1e6]}})
    with pytest.raises(ValueError, match="inputs.link.*expected one of"):
        Study(inputs={"link": {"pick": ["a"]}})
    bad = _spec(tmp_path, "[study]\nseed = 1\n[inptus]\n", "bad.toml")
    with pytest.raises(ValueError, match=r"bad\.toml.*inptus"):
        Study.from_toml(bad)
    # A value the simulator refuses is the trial's error, kept in its row.
    r = Study(base={"payload_mass_kg": -1.0}, seed=1).run(1, progress=False)
    assert "payload_mass_kg" in r.rows[0]["error"]
    assert r.summary()["errors"] == 1


def test_threads_and_ray_give_identical_results(tmp_path, reference):
    rows = reference.rows
    assert [r["trial"] for r in rows] == list(range(6))
    assert all(r["error"] is None for r in rows), [r["error"] for r in rows]
    # Six different cells were run, not one six times.
    assert len({r["digest"] for r in rows}) == 6
    assert len({r["link"] for r in rows}) == 2
    one = Study.from_toml(_spec(tmp_path)).run(6, backend="threads", workers=1, progress=False)
    assert _stable(one.rows) == _stable(rows)
    ray_rows = Study.from_toml(_spec(tmp_path)).run(
        6, backend="ray", workers=2, progress=False, ray_init={"num_cpus": 2}
    ).rows
    assert _stable(ray_rows) == _stable(rows)


def test_a_killed_study_resumes_without_repeating_or_losing_trials(tmp_path, reference):
    spec = _spec(tmp_path)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "cellctl.study", str(spec), "--trials", "6", "--workers", "2",
           "--out", str(out), "--flush-every", "1", "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    parts = out / "trials"
    # Killed once two trials are on disk (generous deadline: this host stalls at times).
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(parts.glob("part-*.parquet"))) < 2 and proc.poll() is None:
        time.sleep(0.05)
    assert proc.poll() is None, "the study finished before it could be killed"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    before = sorted(r["trial"] for p in parts.glob("part-*.parquet") for r in pq.read_table(p).to_pylist())
    assert 2 <= len(before) < 6, before
    assert len(before) == len(set(before))
    assert not (out / "results.parquet").exists()

    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"{6 - len(before)} trials run on threads" in done.stderr, done.stderr
    assert f"{len(before)} resumed" in done.stderr, done.stderr
    rows = pq.read_table(out / "results.parquet").to_pylist()
    assert [r["trial"] for r in rows] == list(range(6))
    assert _stable(rows) == _stable(reference.rows)
    # Every part together holds each trial exactly once.
    all_parts = sorted(r["trial"] for p in parts.glob("part-*.parquet") for r in pq.read_table(p).to_pylist())
    assert all_parts == list(range(6))
    assert (out / "summary.md").read_text().startswith("# small: 6 trials")
    assert (out / "failure_by_input.png").stat().st_size > 1000
    # Another study on the same directory is refused, not mixed in.
    other = _spec(tmp_path, SMALL.replace("seed = 11", "seed = 12"), "other.toml")
    with pytest.raises(StudyDirError, match="another study"):
        Study.from_toml(other).run(6, out=out, progress=False)


def test_wilson_interval_matches_published_values():
    # Wilson score 95 % intervals (Newcombe 1998, table I: 0/10, 1/29 and 81/263 among them).
    lo, hi = wilson(0, 10)
    assert lo == 0.0 and abs(hi - 0.2775) < 5e-5
    lo, hi = wilson(1, 29)
    assert abs(lo - 0.0061) < 5e-5 and abs(hi - 0.1718) < 5e-5
    lo, hi = wilson(81, 263)
    assert abs(lo - 0.2553) < 5e-5 and abs(hi - 0.3662) < 5e-5


def synthetic(inputs):
    """Fails exactly when u < 0.3; v is noise that must not matter."""
    failed = inputs["u"] < 0.3
    return {"settled": not failed, "faults": [], "lost_contact": False, "peak_ratio": 1.0 + inputs["v"]}


def test_the_summary_is_right_on_a_trial_with_a_known_failure_rate():
    s = Study(inputs={"u": {"uniform": [0, 1]}, "v": {"uniform": [0, 1]}}, seed=5, trial=synthetic)
    n = 4000
    res = s.run(n, workers=2, progress=False)
    summ = res.summary()
    expected = sum(1 for i in range(n) if s.trial_inputs(i)["u"] < 0.3)
    f = summ["outcomes"]["failure"]
    assert f["count"] == expected == summ["outcomes"]["not_settled"]["count"]
    assert summ["outcomes"]["fault"]["count"] == 0
    assert f["p"] == expected / n
    lo, hi = f["ci95"]
    assert lo < 0.3 < hi
    half = 1.96 * math.sqrt(0.3 * 0.7 / n)
    assert abs((hi - lo) / 2 - half) < 0.05 * half
    sens = summ["sensitivity"]
    assert [e["input"] for e in sens] == ["u", "v"]
    assert sens[0]["spread"] > 0.95 and sens[1]["spread"] < 0.1
    assert sens[0]["spearman"] < -0.5 and abs(sens[1]["spearman"]) < 0.1
    pr = summ["metrics"]["peak_ratio"]
    assert pr["n"] == n and 1.0 <= pr["p05"] < pr["p50"] < pr["p95"] <= 2.0


def gain_trial(inputs):
    """Failure probability = gain; time to settled 1.5 - gain: faster with more gain."""
    return {"settled": inputs["u"] >= inputs["gain"], "faults": [], "lost_contact": False,
            "time_to_settled_s": 1.5 - inputs["gain"]}


@pytest.mark.parametrize("method", ["random", "optuna"])
def test_tuning_picks_the_rarest_failure_within_the_cycle_budget(method):
    s = Study(inputs={"u": {"uniform": [0, 1]}}, settings={"gain": {"uniform": [0, 1]}}, seed=9, trial=gain_trial)
    res = tune(s, candidates=12, trials_per_candidate=200, cycle_budget_s=1.2, method=method, workers=2)
    gains = [c["settings"]["gain"] for c in res["candidates"]]
    assert len(gains) == 12 and len(set(gains)) == 12
    feasible = [g for g in gains if 1.5 - g <= 1.2]
    assert feasible, gains
    # Every candidate met the same trials: its failure rate is the share of u below its gain.
    us = [s.trial_inputs(i)["u"] for i in range(200)]
    for c in res["candidates"]:
        assert c["failure_p"] == sum(u < c["settings"]["gain"] for u in us) / 200
    # The fewest failures among the feasible; of equal counts (no u between two gains), the
    # faster cycle.
    best = min(feasible, key=lambda g: (sum(u < g for u in us), 1.5 - g))
    assert res["best"]["settings"]["gain"] == best


def test_the_example_study_runs_on_both_backends(tmp_path):
    base = [sys.executable, "-m", "cellctl.study", str(EXAMPLE), "--trials", "2", "--workers", "2", "--quiet"]
    outs = {}
    for name, extra in [("threads", []), ("ray", ["--ray"])]:
        out = tmp_path / name
        r = subprocess.run(base + ["--out", str(out)] + extra, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr
        assert "# contact: 2 trials" in r.stdout
        assert f"2 trials run on {name}" in r.stderr
        for f in ("results.parquet", "summary.json", "summary.md", "metrics.png"):
            assert (out / f).exists(), f
        outs[name] = _stable(pq.read_table(out / "results.parquet").to_pylist())
    assert outs["threads"] == outs["ray"]


def test_every_uncertain_input_reaches_the_simulation():
    """Each input changes the run (its digest) from the nominal one."""
    from cellctl.study import contact_trial

    short = {"config.contact.hold_s": 0.3, "seed": 1}
    knobs = {
        "cad_error_mm": 3.0, "stiffness_n_per_m": 3e4, "link": "rt-4ms", "delay_scale": 2.0,
        "base_error_z_mm": 1.5, "payload_mass_kg": 0.06, "sensor_noise_n": 0.05, "sensor_bias_z_n": 1.0,
        "seed": 2, "config.approach.uncertainty_mm": 6.0,
    }
    nominal = contact_trial(dict(short))
    assert nominal["settled"] and not nominal["faults"]
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(2) as pool:
        out = dict(zip(knobs, pool.map(lambda k: contact_trial({**short, k: knobs[k]}), knobs)))
    for k, r in out.items():
        assert r["digest"] != nominal["digest"], k
    # The delay changes the run but not the promised bound (planned for the profile's delay).
    assert out["delay_scale"]["bound_n"] == nominal["bound_n"]


def test_a_trial_that_meets_the_surface_at_transfer_speed_complies_before_the_stroke():
    """The example study's trial 38: the surface 13.15 mm above the CAD under a ±4.98 mm band, met
    during the 100 mm/s transfer. Without detection on the transfer the bellows reached its 8 mm
    stroke and the force limit latched (an independent lumped model of the chain said so too:
    crates/lab/tests/plant_reference.rs); now the transfer's detector declares the contact and the
    force controller takes over: no fault, the bellows well inside its stroke, the force held at
    its setpoint, the part kept (collision-held)."""
    from cellctl.study import contact_trial

    r = contact_trial({
        "cad_error_mm": 13.149794369879258, "stiffness_n_per_m": 146277.09390099483,
        "link": "rt-4ms", "delay_scale": 1.41, "base_error_z_mm": -1.24, "payload_mass_kg": 0.025,
        "config.approach.uncertainty_mm": 4.98, "config.approach.max_excess_n": 2.49, "seed": 1,
    })
    assert r["faults"] == [] and r["collision"] == "comply" and r["end"] == "collision-held", r
    assert r["peak_force_n"] <= 30.0, r
    assert r["max_bellows_compression_mm"] < 7.0, r
    assert r["settled"], r


def test_a_study_trial_reruns_from_the_cli_with_the_studys_digest(tmp_path, cellctl_bin):
    """`python -m cellctl.study SPEC --trial N` prints trial N's inputs; `cellctl experiment
    --trial-inputs` runs them (or the results row itself) to the digest the study's row has."""
    import json

    spec = _spec(tmp_path)
    study = Study.from_toml(spec)
    res = study.run(3, backend="threads", workers=2, progress=False)
    for row in res.rows[1:3]:
        n = row["trial"]
        shown = subprocess.run([sys.executable, "-m", "cellctl.study", str(spec), "--trial", str(n)],
                               capture_output=True, text=True, timeout=60)
        assert shown.returncode == 0, shown.stderr
        inputs = json.loads(shown.stdout)
        assert inputs == study.trial_inputs(n)
        for name, doc in [("inputs", inputs), ("row", row)]:
            f = tmp_path / f"trial{n}-{name}.json"
            f.write_text(json.dumps(doc))
            out = subprocess.run([cellctl_bin, "experiment", "--scenario", "contact", "--trial-inputs", str(f),
                                  "--json"], capture_output=True, text=True, timeout=300)
            r = json.loads(out.stdout)
            assert out.returncode == r["exit_code"], out.stderr
            assert r["digest"] == row["digest"], (name, n, row, r["end"])
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"cad_error_mm": 1.0, "stifness_n_per_m": 1e4}))
    out = subprocess.run([cellctl_bin, "experiment", "--scenario", "contact", "--trial-inputs", str(bad)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 1 and "stifness_n_per_m" in out.stderr and str(bad) in out.stderr, out.stderr


def test_the_summary_lists_the_failing_trials_inputs():
    from cellctl.study.summary import markdown, summarise

    rows = [
        {"trial": 0, "cad_error_mm": 1.0, "link": "rt-4ms", "seed": 5, "faults": [], "settled": True,
         "lost_contact": False, "end": "contact-held", "collision": None, "error": None},
        {"trial": 1, "cad_error_mm": 19.0, "link": "rt-4ms", "seed": 6, "faults": [], "settled": True,
         "lost_contact": False, "end": "collision-held", "collision": "comply", "error": None},
        {"trial": 2, "cad_error_mm": -30.0, "link": "hses-step", "seed": 7, "faults": [], "settled": False,
         "lost_contact": False, "end": "no-contact", "collision": None, "error": None},
    ]
    s = summarise(rows, ["cad_error_mm"])
    assert s["outcomes"]["collision"]["count"] == 1
    assert s["outcomes"]["no_contact"]["count"] == 1
    assert s["outcomes"]["failure"]["count"] == 2
    assert [f["trial"] for f in s["failing"]] == [1, 2]
    assert s["failing"][0]["why"] == ["collision (comply)"]
    assert s["failing"][1]["why"] == ["no contact", "not settled"]
    assert s["failing"][0]["inputs"] == {"cad_error_mm": 19.0, "link": "rt-4ms", "seed": 6}
    md = markdown(s)
    assert "| 1 | collision (comply) | cad_error_mm=19, link=rt-4ms, seed=6 |" in md


def test_the_fast_plant_gives_the_full_plants_verdicts_where_studies_may_use_it():
    """The fast plant against the full one on trials of the example study's kind on streaming
    links (where studies may use it): the same verdicts, peaks within 15 % (the allowance where a
    fault latches, as trial 38's does; the others agree within 10 % in the 200-trial comparison of
    docs/plant.md); refused on hses-step."""
    from cellctl.study import contact_trial

    trials = [
        {"cad_error_mm": 4.0, "stiffness_n_per_m": 3e3, "link": "stream-1khz", "seed": 3},
        {"cad_error_mm": 9.0, "stiffness_n_per_m": 2e5, "link": "rt-4ms", "delay_scale": 1.3, "seed": 4},
        {"cad_error_mm": 13.149794369879258, "stiffness_n_per_m": 146277.09390099483,
         "link": "rt-4ms", "delay_scale": 1.41, "base_error_z_mm": -1.24, "payload_mass_kg": 0.025,
         "config.approach.uncertainty_mm": 4.98, "config.approach.max_excess_n": 2.49, "seed": 1},
    ]
    for t in trials:
        full = contact_trial({**t, "plant": "full"})
        fast = contact_trial({**t, "plant": "fast"})
        for k in ("faults", "lost_contact", "settled"):
            assert full[k] == fast[k], (t, k, full, fast)
        assert abs(full["peak_force_n"] - fast["peak_force_n"]) <= 0.15 * full["peak_force_n"], (t, full, fast)
    no_plant = contact_trial({"link": "rt-4ms", "seed": 1})
    assert no_plant["plant"] == "full"
    with pytest.raises(ValueError, match="hses-step"):
        contact_trial({"link": "hses-step", "plant": "fast"})
