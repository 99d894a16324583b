"""Controller settings that make failure rarest within a cycle-time budget.

Each candidate (a value for every setting of the study) is run on the same trials — the same
uncertain inputs and sensor seeds, only the settings differ — and scored by its failure
probability; a candidate whose 95th-percentile time to settled exceeds the budget, or that
never settles, is infeasible. Candidates come from random search over the settings'
distributions (seeded), or from Optuna's TPE sampler (``method="optuna"``, if installed).
"""

from __future__ import annotations

import contextlib
from typing import Any, Dict, List, Optional

from . import dist as _dist
from .core import Study, _plain, _rng, ray_session


def _evaluate(study: Study, values: Dict[str, Any], trials: int, budget_s: Optional[float], **run) -> Dict[str, Any]:
    res = study.with_settings(values).run(trials, **run)
    s = res.summary()
    fail = s["outcomes"]["failure"]
    tts = s["metrics"].get("time_to_settled_s")
    p95 = tts["p95"] if tts else None
    feasible = s["errors"] == 0 and (budget_s is None or (p95 is not None and p95 <= budget_s))
    return {
        "settings": dict(values),
        "failure_p": fail["p"],
        "failure_ci95": fail["ci95"],
        "time_to_settled_p95_s": p95,
        "errors": s["errors"],
        "feasible": feasible,
    }


def _best(table: List[Dict[str, Any]]) -> Optional[Dict[str, Any]]:
    ok = [c for c in table if c["feasible"] and c["failure_p"] is not None]
    if not ok:
        return None
    return min(ok, key=lambda c: (c["failure_p"], c["time_to_settled_p95_s"] or 0.0))


def tune(
    study: Study,
    candidates: int = 16,
    trials_per_candidate: int = 32,
    cycle_budget_s: Optional[float] = None,
    method: str = "random",
    seed: Optional[int] = None,
    **run: Any,
) -> Dict[str, Any]:
    """Searches ``study.settings``; returns ``{"best": candidate or None, "candidates": [...]}``,
    each candidate with its settings, failure probability (and 95 % interval), 95th-percentile
    time to settled and feasibility. ``run`` goes to :meth:`Study.run` (backend, workers, ...)."""
    if not study.settings:
        raise ValueError("tune: the study has no [settings] to search")
    if method not in ("random", "optuna"):
        raise ValueError(f"tune: method={method!r}: expected 'random' or 'optuna'")
    if candidates < 1 or trials_per_candidate < 1:
        raise ValueError("tune: candidates and trials_per_candidate must be >= 1")
    if cycle_budget_s is not None and not cycle_budget_s > 0:
        raise ValueError(f"tune: cycle_budget_s={cycle_budget_s!r}: expected > 0 s")
    seed = study.seed if seed is None else seed
    run.setdefault("progress", False)
    if run.get("backend") == "ray":
        # One Ray session for every candidate, not one each.
        session = ray_session(run.get("workers"), run.get("address"), run.get("ray_init"))
    else:
        session = contextlib.nullcontext()
    with session:
        table = _search(study, candidates, trials_per_candidate, cycle_budget_s, method, seed, run)
    return {"best": _best(table), "candidates": table, "cycle_budget_s": cycle_budget_s,
            "trials_per_candidate": trials_per_candidate, "method": method}


def _search(study, candidates, trials_per_candidate, cycle_budget_s, method, seed, run) -> List[Dict[str, Any]]:
    table: List[Dict[str, Any]] = []
    if method == "random":
        for c in range(candidates):
            values = {k: _plain(d.sample(_rng(seed, c, f"tune:{k}"))) for k, d in sorted(study.settings.items())}
            table.append(_evaluate(study, values, trials_per_candidate, cycle_budget_s, **run))
    elif method == "optuna":
        try:
            import optuna
        except ModuleNotFoundError as e:
            raise RuntimeError("method='optuna' needs Optuna: pip install optuna") from e
        optuna.logging.set_verbosity(optuna.logging.WARNING)

        def suggest(trial, name, d):
            if isinstance(d, _dist.Uniform):
                return trial.suggest_float(name, d.low, d.high)
            if isinstance(d, _dist.LogUniform):
                return trial.suggest_float(name, d.low, d.high, log=True)
            if isinstance(d, _dist.Choice):
                return trial.suggest_categorical(name, list(d.values))
            if isinstance(d, _dist.Fixed):
                return d.value
            raise ValueError(f"settings.{name}: method='optuna' searches uniform, loguniform or choice ranges")

        def objective(trial):
            values = {k: suggest(trial, k, d) for k, d in sorted(study.settings.items())}
            row = _evaluate(study, values, trials_per_candidate, cycle_budget_s, **run)
            table.append(row)
            # Infeasible candidates rank after every feasible one.
            return row["failure_p"] + (0.0 if row["feasible"] else 1.0)

        search = optuna.create_study(direction="minimize", sampler=optuna.samplers.TPESampler(seed=seed))
        search.optimize(objective, n_trials=candidates)
    else:
        raise ValueError(f"tune: method={method!r}: expected 'random' or 'optuna'")
    return table


__all__ = ["tune"]
