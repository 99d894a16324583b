"""Trials per second on threads and on local Ray in one run, and the overhead Ray adds per trial.

The overhead is measured twice: with a trial that does nothing (the round trip of one task
through Ray: scheduling, argument and result serialisation), and on the real trials as the
difference between Ray's and the threads' wall time per trial times the workers.
"""

from __future__ import annotations

import time
from typing import Any, Dict

from .core import Study


def noop_trial(inputs: Dict[str, Any]) -> Dict[str, Any]:
    """A trial that does no work (for measuring a backend's own cost)."""
    return {"settled": True}


def bench(study: Study, trials: int, workers: int) -> Dict[str, Any]:
    from .core import ray_session

    out: Dict[str, Any] = {"trials": trials, "workers": workers}
    t = time.perf_counter()
    threads = study.run(trials, backend="threads", workers=workers, progress=False)
    out["threads_s"] = time.perf_counter() - t
    with ray_session(workers) as ray:
        # Ray's start-up (seconds) is not per trial: a warm-up task first.
        ray.get(ray.remote(noop_trial).remote({}))
        t = time.perf_counter()
        ray_res = study.run(trials, backend="ray", workers=workers, progress=False)
        out["ray_s"] = time.perf_counter() - t
        noop = Study(base=study.base, seed=study.seed, trial=noop_trial, name="noop")
        n_noop = max(200, trials)
        t = time.perf_counter()
        noop.run(n_noop, backend="ray", workers=workers, progress=False)
        out["ray_noop_ms_per_trial"] = (time.perf_counter() - t) / n_noop * 1e3
        t = time.perf_counter()
        noop.run(n_noop, backend="threads", workers=workers, progress=False)
        out["threads_noop_ms_per_trial"] = (time.perf_counter() - t) / n_noop * 1e3
    out["identical"] = threads.deterministic_rows() == ray_res.deterministic_rows()
    out["threads_trials_per_s"] = trials / out["threads_s"]
    out["ray_trials_per_s"] = trials / out["ray_s"]
    out["ray_overhead_ms_per_trial"] = (out["ray_s"] - out["threads_s"]) * workers / trials * 1e3
    sims = [r.get("wall_time_s") for r in threads.rows if r.get("wall_time_s") is not None]
    out["trial_wall_s_mean"] = sum(sims) / len(sims) if sims else None
    return out


def markdown(b: Dict[str, Any]) -> str:
    return "\n".join([
        f"{b['trials']} trials, {b['workers']} workers (results identical: {b['identical']})",
        "",
        "| backend | trials/s | no-op trial (ms) |",
        "|---|---|---|",
        f"| threads | {b['threads_trials_per_s']:.2f} | {b['threads_noop_ms_per_trial']:.3f} |",
        f"| ray (local) | {b['ray_trials_per_s']:.2f} | {b['ray_noop_ms_per_trial']:.3f} |",
        "",
        f"Ray's overhead per trial on the real trials: {b['ray_overhead_ms_per_trial']:.1f} ms "
        f"(mean simulated trial {b['trial_wall_s_mean']:.3f} s of one worker's wall time).",
        "",
    ])


__all__ = ["bench", "noop_trial", "markdown"]
