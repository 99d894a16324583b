"""A study's summary: outcome probabilities with confidence intervals, the metrics'
distributions, which inputs matter, and PNG plots.

- Probabilities: the fraction of trials (errors excluded) with a safety fault, a collision on the
  transfer, lost contact, no contact, not settled, or any of these (a failure), each with the
  Wilson score 95 % interval, which stays inside [0, 1] and is honest at 0 or n failures.
- The failing trials: each with what made it fail and its inputs, which
  ``cellctl experiment --scenario contact --trial-inputs`` re-runs.
- Sensitivity: for each varied input the trials are grouped (a numeric input by its quartiles,
  a categorical one by value) and the spread of the failure rate across the groups is the
  input's score: how much the failure rate moves with that input alone. For numeric inputs the
  Spearman rank correlation with failure is given beside it.
"""

from __future__ import annotations

import collections
import math
from pathlib import Path
from typing import Any, Dict, List

import numpy as np

from .core import collision, failure, fault, no_contact

Z95 = 1.959963984540054
METRICS = ("peak_force_n", "peak_ratio", "first_touch_s", "settling_s", "time_to_settled_s", "rms_error_n")


def wilson(k: int, n: int, z: float = Z95) -> List[float]:
    """The Wilson score interval of a proportion ``k / n``."""
    if n == 0:
        return [0.0, 1.0]
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return [max(0.0, c - h), min(1.0, c + h)]


def rank(x: np.ndarray) -> np.ndarray:
    """Ranks from 1, ties given their average rank."""
    order = np.argsort(x, kind="mergesort")
    r = np.empty(len(x), float)
    xs = x[order]
    i = 0
    while i < len(x):
        j = i
        while j + 1 < len(x) and xs[j + 1] == xs[i]:
            j += 1
        r[order[i : j + 1]] = (i + j) / 2 + 1
        i = j + 1
    return r


def spearman(x, y) -> float | None:
    x, y = np.asarray(x, float), np.asarray(y, float)
    if len(x) < 3:
        return None
    rx, ry = rank(x), rank(y)
    if rx.std() == 0 or ry.std() == 0:
        return None
    return float(np.corrcoef(rx, ry)[0, 1])


def _outcomes(rows) -> Dict[str, Any]:
    checks = {
        "fault": fault,
        "collision": collision,
        "lost_contact": lambda r: bool(r.get("lost_contact")),
        "no_contact": no_contact,
        "not_settled": lambda r: not bool(r.get("settled", True)),
        "failure": failure,
    }
    n = len(rows)
    out = {}
    for name, f in checks.items():
        k = sum(1 for r in rows if f(r))
        out[name] = {"count": k, "p": k / n if n else None, "ci95": wilson(k, n)}
    return out


def _distribution(values: List[float]) -> Dict[str, Any]:
    v = np.asarray(values, float)
    q = np.quantile(v, [0.05, 0.5, 0.95])
    return {"n": len(v), "mean": float(v.mean()), "p05": float(q[0]), "p50": float(q[1]), "p95": float(q[2]),
            "max": float(v.max())}


def _groups(rows, name: str) -> List[Dict[str, Any]]:
    values = [r.get(name) for r in rows]
    failed = np.array([failure(r) for r in rows], bool)
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
    groups = []
    if numeric and len(set(values)) > 4:
        x = np.asarray(values, float)
        edges = np.quantile(x, [0.25, 0.5, 0.75])
        which = np.searchsorted(edges, x, side="right")
        for g in range(4):
            m = which == g
            if m.any():
                groups.append({"label": f"{x[m].min():.4g}..{x[m].max():.4g}", "n": int(m.sum()),
                               "failure_rate": float(failed[m].mean())})
    else:
        for v in sorted(set(map(str, values))):
            m = np.array([str(x) == v for x in values])
            groups.append({"label": v, "n": int(m.sum()), "failure_rate": float(failed[m].mean())})
    return groups


def sensitivity(rows, varied: List[str]) -> List[Dict[str, Any]]:
    out = []
    failed = [1.0 if failure(r) else 0.0 for r in rows]
    for name in varied:
        if not rows:
            break
        groups = _groups(rows, name)
        rates = [g["failure_rate"] for g in groups]
        values = [r.get(name) for r in rows]
        numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
        out.append({
            "input": name,
            "spread": max(rates) - min(rates) if rates else 0.0,
            "spearman": spearman(values, failed) if numeric else None,
            "groups": groups,
        })
    out.sort(key=lambda s: (-s["spread"], s["input"]))
    return out


def _why(r) -> List[str]:
    """What made a row a failure, in the outcome's names."""
    why = [f"fault {c}" for c in (r.get("faults") or [])]
    if collision(r):
        why.append(f"collision ({r['collision']})")
    if r.get("lost_contact"):
        why.append("lost contact")
    if no_contact(r):
        why.append("no contact")
    if not r.get("settled", True):
        why.append("not settled")
    return why


def _inputs(r) -> Dict[str, Any]:
    """The row's trial inputs (what ``cellctl experiment --trial-inputs`` takes)."""
    from .trial import KNOWN

    return {k: v for k, v in sorted(r.items()) if k in KNOWN or k.startswith("config.")}


def summarise(rows: List[Dict[str, Any]], varied: List[str]) -> Dict[str, Any]:
    ok = [r for r in rows if not r.get("error")]
    errors = [r for r in rows if r.get("error")]
    metrics = {}
    for m in METRICS:
        vals = [r[m] for r in ok if isinstance(r.get(m), (int, float)) and not isinstance(r.get(m), bool)]
        if vals:
            metrics[m] = _distribution(vals)
    causes = collections.Counter(c for r in ok for c in (r.get("faults") or []))
    failing = [
        {"trial": r.get("trial"), "why": _why(r), "inputs": _inputs(r)} for r in ok if failure(r)
    ]
    return {
        "trials": len(rows),
        "errors": len(errors),
        "first_errors": [f"trial {r['trial']}: {r['error']}" for r in errors[:5]],
        "outcomes": _outcomes(ok),
        "fault_causes": dict(sorted(causes.items())),
        "failing": failing,
        "metrics": metrics,
        "sensitivity": sensitivity(ok, varied),
    }


def markdown(s: Dict[str, Any], title: str = "study") -> str:
    lines = [f"# {title}: {s['trials']} trials", ""]
    if s["errors"]:
        lines += [f"**{s['errors']} trials raised** (not counted below): " + "; ".join(s["first_errors"]), ""]
    lines += ["| outcome | trials | probability | 95 % interval |", "|---|---|---|---|"]
    for name, o in s["outcomes"].items():
        p = "—" if o["p"] is None else f"{o['p']:.3f}"
        lines.append(f"| {name.replace('_', ' ')} | {o['count']} | {p} | {o['ci95'][0]:.3f} – {o['ci95'][1]:.3f} |")
    if s["fault_causes"]:
        lines += ["", "Fault causes: " + ", ".join(f"{k} {v}" for k, v in s["fault_causes"].items())]
    failing = s.get("failing") or []
    if failing:
        lines += ["", f"Failing trials ({len(failing)}; re-run one with `python -m cellctl.study SPEC "
                  "--trial N > t.json` and `cellctl experiment --scenario contact --trial-inputs t.json "
                  "--record t.mcap`):", "",
                  "| trial | why | inputs |", "|---|---|---|"]
        for f in failing[:50]:
            ins = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in f["inputs"].items())
            lines.append(f"| {f['trial']} | {'; '.join(f['why'])} | {ins} |")
        if len(failing) > 50:
            lines.append(f"| … | {len(failing) - 50} more in summary.json | |")
    if s["metrics"]:
        lines += ["", "| metric | n | mean | p5 | median | p95 | max |", "|---|---|---|---|---|---|---|"]
        for m, d in s["metrics"].items():
            lines.append(f"| {m} | {d['n']} | {d['mean']:.4g} | {d['p05']:.4g} | {d['p50']:.4g} | {d['p95']:.4g} | {d['max']:.4g} |")
    if s["sensitivity"]:
        lines += ["", "Which inputs matter (failure rate across quartiles or values):", "",
                  "| input | spread | Spearman ρ | failure rate by group |", "|---|---|---|---|"]
        for e in s["sensitivity"]:
            rho = "—" if e["spearman"] is None else f"{e['spearman']:+.2f}"
            g = ", ".join(f"{x['label']}: {x['failure_rate']:.2f} (n={x['n']})" for x in e["groups"])
            lines.append(f"| {e['input']} | {e['spread']:.3f} | {rho} | {g} |")
    return "\n".join(lines) + "\n"


def plots(rows: List[Dict[str, Any]], varied: List[str], directory: Path) -> List[Path]:
    """``failure_by_input.png`` (the failure rate per group of each varied input, the most
    influential first) and ``metrics.png`` (histograms of the metrics); needs matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ModuleNotFoundError as e:
        raise RuntimeError("plots need matplotlib: pip install matplotlib") from e
    directory.mkdir(parents=True, exist_ok=True)
    ok = [r for r in rows if not r.get("error")]

    def grid(items, name, draw, height):
        """One small plot per item, three to a row, saved as ``name``."""
        cols = min(3, len(items))
        nrows = math.ceil(len(items) / cols)
        fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, height * nrows), squeeze=False)
        for ax, item in zip(axes.flat, items):
            draw(ax, item)
        for ax in list(axes.flat)[len(items):]:
            ax.axis("off")
        fig.tight_layout()
        p = directory / name
        fig.savefig(p, dpi=110)
        plt.close(fig)
        return p

    def bars(ax, e):
        labels = [g["label"] for g in e["groups"]]
        ax.bar(range(len(labels)), [g["failure_rate"] for g in e["groups"]], color="#c0504d")
        ax.set_xticks(range(len(labels)), labels, rotation=30, ha="right", fontsize=7)
        ax.set_ylim(0, 1)
        ax.set_title(f"{e['input']} (spread {e['spread']:.2f})", fontsize=9)
        ax.set_ylabel("failure rate", fontsize=8)

    def numbers(m):
        return [r[m] for r in ok if isinstance(r.get(m), (int, float)) and not isinstance(r.get(m), bool)]

    def histogram(ax, m):
        v = numbers(m)
        ax.hist(v, bins=min(40, max(5, len(v) // 5)), color="#4f81bd")
        ax.set_title(f"{m} (n={len(v)})", fontsize=9)

    written = []
    sens = sensitivity(ok, varied)[:9]
    if sens:
        written.append(grid(sens, "failure_by_input.png", bars, 3.2))
    present = [m for m in METRICS if numbers(m)]
    if present:
        written.append(grid(present, "metrics.png", histogram, 3.0))
    return written


__all__ = ["summarise", "markdown", "plots", "wilson", "spearman", "sensitivity"]
