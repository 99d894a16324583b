"""python -m cellctl.study SPEC.toml [--trials N] [--ray [ADDRESS]] [--out DIR] [--tune] [--bench]
[--trial N]"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .core import Study
from .summary import markdown


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m cellctl.study", description=(
        "Runs a robustness study of the contact cell: trials drawn from SPEC.toml's distributions, "
        "rows written to OUT/trials as they finish (a rerun on OUT resumes), then the summary "
        "(OUT/summary.md, summary.json) and plots (OUT/*.png)."))
    p.add_argument("spec", help="the study's TOML file")
    p.add_argument("--trials", type=int, help="number of trials (default: [study] trials)")
    p.add_argument("--ray", nargs="?", const="local", metavar="ADDRESS",
                   help="run on Ray: a local instance, or the cluster at ADDRESS (e.g. ray://head:10001 or auto)")
    p.add_argument("--workers", type=int, help="threads, or CPUs of the local Ray instance (default: all cores)")
    p.add_argument("--out", type=Path, help="output directory (default: ./<study name>-study)")
    p.add_argument("--flush-every", type=int, default=32, help="rows per Parquet part (default 32)")
    p.add_argument("--tune", action="store_true", help="search [settings] as [tune] says instead of one study")
    p.add_argument("--bench", action="store_true", help="time threads against local Ray on --trials trials")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.add_argument("--trial", type=int, metavar="N",
                   help="print trial N's inputs as one JSON object and run nothing: "
                        "`cellctl experiment --scenario contact --trial-inputs FILE` re-runs it")
    a = p.parse_args(argv)
    try:
        study = Study.from_toml(a.spec)
    except (OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if a.trial is not None:
        if a.trial < 0:
            print(f"error: --trial {a.trial}: expected a trial index >= 0", file=sys.stderr)
            return 2
        print(json.dumps(study.trial_inputs(a.trial), sort_keys=True))
        return 0
    trials = a.trials if a.trials is not None else study.trials
    if trials is None:
        print(f"error: {a.spec}: no trial count: give --trials or [study] trials", file=sys.stderr)
        return 2
    backend = "ray" if a.ray else "threads"
    address = None if a.ray in (None, "local") else a.ray
    out = a.out or Path(f"{study.name}-study")
    if a.bench:
        from .bench import bench, markdown as bench_md

        b = bench(study, trials, a.workers or 2)
        print(bench_md(b))
        out.mkdir(parents=True, exist_ok=True)
        (out / "bench.json").write_text(json.dumps(b, indent=2))
        return 0
    run = dict(backend=backend, workers=a.workers, address=address)
    if a.tune:
        from .tune import tune

        t = study.tune_spec
        unknown = set(t) - {"candidates", "trials_per_candidate", "cycle_budget_s", "method", "seed"}
        if unknown:
            print(f"error: {a.spec}: [tune] has unknown keys {sorted(unknown)}", file=sys.stderr)
            return 2
        res = tune(study, candidates=t.get("candidates", 16), trials_per_candidate=t.get("trials_per_candidate", trials),
                   cycle_budget_s=t.get("cycle_budget_s"), method=t.get("method", "random"), seed=t.get("seed"), **run)
        out.mkdir(parents=True, exist_ok=True)
        (out / "tune.json").write_text(json.dumps(res, indent=2))
        print("| candidate | settings | failure p | 95 % interval | time to settled p95 (s) | feasible |")
        print("|---|---|---|---|---|---|")
        for i, c in enumerate(res["candidates"]):
            s = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in c["settings"].items())
            p95 = "—" if c["time_to_settled_p95_s"] is None else f"{c['time_to_settled_p95_s']:.3f}"
            print(f"| {i} | {s} | {c['failure_p']:.3f} | {c['failure_ci95'][0]:.3f} – {c['failure_ci95'][1]:.3f} | {p95} | {c['feasible']} |")
        best = res["best"]
        print(f"\nbest: {best['settings'] if best else 'none feasible'}")
        return 0
    res = study.run(trials, out=out, progress=not a.quiet, flush_every=a.flush_every, **run)
    s = res.summary()
    md = markdown(s, study.name)
    (out / "summary.json").write_text(json.dumps(s, indent=2))
    (out / "summary.md").write_text(md)
    print(md)
    try:
        pngs = res.plots(out)
    except RuntimeError as e:
        print(f"warning: plots skipped: {e}", file=sys.stderr)
        pngs = []
    print(f"{res.ran} trials run on {backend} in {res.wall_time_s:.1f} s "
          f"({res.ran / res.wall_time_s if res.wall_time_s > 0 else 0:.2f} trials/s); "
          f"{len(res.rows) - res.ran} resumed from {out}", file=sys.stderr)
    for f in [out / "results.parquet", out / "summary.md", *pngs]:
        print(f"wrote {f}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
