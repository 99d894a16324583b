"""A study: a base scenario, distributions over its uncertain inputs and controller settings, and
the trials drawn from them, run on threads or on Ray.

Reproducible by construction: trial ``i``'s inputs are drawn from a generator seeded with
``(seed, i)`` alone, in a fixed order of names, so they do not depend on the backend, the number
of workers, the order trials finish in, or on a resume; each simulated run is deterministic.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import hashlib
import itertools
import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, Iterable, List, Optional

import numpy as np

from . import dist as _dist
from .store import Store
from .trial import contact_trial

TrialFn = Callable[[Dict[str, Any]], Dict[str, Any]]

# Columns of a row that are not deterministic (compare rows without them).
VOLATILE = ("wall_time_s",)


def _execute(trial_fn: TrialFn, index: int, inputs: Dict[str, Any]) -> Dict[str, Any]:
    """One trial's row: its index, inputs and metrics; a trial that raises keeps its error."""
    row: Dict[str, Any] = {"trial": index, **inputs}
    try:
        out = trial_fn(dict(inputs))
    except Exception as e:  # a trial's failure is a result, not the study's end
        row["error"] = f"{type(e).__name__}: {e}"
        return row
    clash = set(out) & set(inputs)
    if clash:
        raise ValueError(f"trial function returned input names as metrics: {sorted(clash)}")
    row.update(out)
    row["error"] = None
    return row


@dataclass
class Study:
    """``base``: fixed inputs; ``inputs``: the uncertain ones; ``settings``: controller settings
    (varied like inputs in :meth:`run`, searched by :func:`cellctl.study.tune`). Values are
    distributions (:mod:`cellctl.study.dist`) or their TOML forms; a plain value is fixed."""

    base: Dict[str, Any] = field(default_factory=dict)
    inputs: Dict[str, Any] = field(default_factory=dict)
    settings: Dict[str, Any] = field(default_factory=dict)
    seed: int = 0
    trial: TrialFn = contact_trial
    name: str = "study"
    #: The trial count the TOML file asks for (``[study] trials``).
    trials: Optional[int] = None
    #: The ``[tune]`` table of the TOML file.
    tune_spec: Dict[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        if not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed={self.seed!r}: expected an integer >= 0")
        self.inputs = {k: _dist.parse(f"inputs.{k}", v) for k, v in self.inputs.items()}
        self.settings = {k: _dist.parse(f"settings.{k}", v) for k, v in self.settings.items()}
        both = (set(self.base) & set(self.inputs)) | (set(self.base) & set(self.settings)) | (
            set(self.inputs) & set(self.settings)
        )
        if both:
            raise ValueError(f"{sorted(both)}: each name belongs to one of base, inputs, settings")
        if "seed" in self.inputs or "seed" in self.settings:
            raise ValueError("`seed` is drawn by the study per trial; set the study's seed instead")
        if self.trial is contact_trial:
            from .trial import native_args

            native_args(self.trial_inputs(0))  # an unknown name fails here, not in every trial

    @classmethod
    def from_toml(cls, path, trial: Optional[TrialFn] = None) -> "Study":
        """A study from its TOML file: ``[study]`` (``name``, ``seed``, ``trials``), ``[base]``,
        ``[inputs]``, ``[settings]``, ``[tune]``; see ``examples/study/contact.toml``."""
        try:
            import tomllib  # Python >= 3.11
        except ModuleNotFoundError:  # pragma: no cover - Python 3.9/3.10
            import tomli as tomllib  # type: ignore
        path = Path(path)
        with open(path, "rb") as f:
            try:
                doc = tomllib.load(f)
            except tomllib.TOMLDecodeError as e:
                raise ValueError(f"{path}: {e}") from e
        unknown = set(doc) - {"study", "base", "inputs", "settings", "tune"}
        if unknown:
            raise ValueError(f"{path}: unknown table(s) {sorted(unknown)}: expected study, base, inputs, settings, tune")
        head = doc.get("study", {})
        try:
            s = cls(
                base=doc.get("base", {}),
                inputs=doc.get("inputs", {}),
                settings=doc.get("settings", {}),
                seed=head.get("seed", 0),
                name=head.get("name", path.stem),
                **({"trial": trial} if trial is not None else {}),
            )
        except ValueError as e:
            raise ValueError(f"{path}: {e}") from e
        s.trials = head.get("trials")
        s.tune_spec = doc.get("tune", {})
        if s.trials is not None and (not isinstance(s.trials, int) or s.trials < 0):
            raise ValueError(f"{path}: study.trials={s.trials!r}: expected an integer >= 0")
        return s

    def describe(self) -> Dict[str, Any]:
        """The study as data (what its fingerprint is taken of)."""
        fn = self.trial
        return {
            "name": self.name,
            "seed": self.seed,
            "trial": f"{getattr(fn, '__module__', '?')}.{getattr(fn, '__qualname__', repr(fn))}",
            "base": self.base,
            "inputs": {k: v.to_spec() for k, v in sorted(self.inputs.items())},
            "settings": {k: v.to_spec() for k, v in sorted(self.settings.items())},
        }

    def fingerprint(self) -> str:
        text = json.dumps(self.describe(), sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def trial_inputs(self, index: int) -> Dict[str, Any]:
        """Trial ``index``'s inputs: the base, each input and setting, and the sensor seed, each
        name drawn from its own generator seeded with (study seed, index, the name) only: adding,
        removing or fixing one name leaves every other draw unchanged."""
        out = dict(self.base)
        for k, d in {**self.inputs, **self.settings}.items():
            out[k] = _plain(d.sample(_rng(self.seed, index, k)))
        out["seed"] = int(_rng(self.seed, index, "seed").integers(1, 2**62))
        return out

    def varied(self) -> List[str]:
        """The names whose values differ between trials."""
        return sorted(k for k, d in {**self.inputs, **self.settings}.items() if d.varied)

    def with_settings(self, values: Dict[str, Any]) -> "Study":
        """The same study with the settings fixed to ``values`` (the uncertain inputs' draws
        unchanged: every candidate of a search meets the same cells)."""
        return Study(
            base=self.base,
            inputs=self.inputs,
            settings={k: _dist.Fixed(values[k]) for k in self.settings},
            seed=self.seed,
            trial=self.trial,
            name=self.name,
        )

    def run(
        self,
        trials: int,
        backend: str = "threads",
        workers: Optional[int] = None,
        address: Optional[str] = None,
        out=None,
        progress: Optional[bool] = None,
        flush_every: int = 32,
        flush_s: float = 2.0,
        ray_init: Optional[Dict[str, Any]] = None,
    ) -> "Results":
        """Runs trials ``0..trials``. ``backend``: ``threads`` (this process's threads) or ``ray``
        (``ray.init(address=address)``: a local instance with ``workers`` CPUs when no address is
        given, the cluster at ``address`` otherwise). With ``out`` (a directory) rows are written
        to Parquet parts as they arrive (each part written whole, then renamed) and a run on the
        same directory resumes: the trials already there are not run again."""
        if not isinstance(trials, int) or trials < 0:
            raise ValueError(f"trials={trials!r}: expected an integer >= 0")
        if backend not in ("threads", "ray"):
            raise ValueError(f"backend={backend!r}: expected 'threads' or 'ray'")
        if workers is not None and (not isinstance(workers, int) or workers < 1):
            raise ValueError(f"workers={workers!r}: expected an integer >= 1")
        store = Store(Path(out), self, flush_every, flush_s) if out is not None else None
        rows: Dict[int, Dict[str, Any]] = {}
        if store is not None:
            rows.update((r["trial"], r) for r in store.rows() if r["trial"] < trials)
        todo = [i for i in range(trials) if i not in rows]
        bar = Progress(trials, len(rows), enabled=sys.stderr.isatty() if progress is None else progress)
        started = time.perf_counter()
        run = _run_threads if backend == "threads" else _run_ray
        try:
            for row in run(self, todo, workers, address, ray_init):
                rows[row["trial"]] = row
                if store is not None:
                    store.add(row)
                bar.update(row)
        finally:
            if store is not None:
                store.close()
            bar.close()
        wall = time.perf_counter() - started
        result = Results(self, [rows[i] for i in sorted(rows)], backend=backend, wall_time_s=wall, ran=len(todo))
        if store is not None:
            store.finish(result)
        return result


def _rng(seed: int, index: int, name: str) -> np.random.Generator:
    key = int.from_bytes(hashlib.sha256(name.encode()).digest()[:8], "little")
    return np.random.default_rng(np.random.SeedSequence([seed, index, key]))


def _plain(v):
    if isinstance(v, np.generic):
        return v.item()
    return v


def _default_workers() -> int:
    return os.cpu_count() or 1


def _windowed(todo: List[int], window: int, submit, wait, result) -> Iterable[Dict[str, Any]]:
    """Rows as trials finish, with at most ``window`` in flight (a million-trial study fits in
    memory): ``submit(i)`` starts trial ``i``, ``wait(pending)`` returns (finished, still pending),
    ``result(handle)`` is a finished trial's row."""
    it = iter(todo)
    pending = [submit(i) for i in itertools.islice(it, window)]
    while pending:
        done, rest = wait(pending)
        pending = list(rest)
        for handle in done:
            yield result(handle)
            nxt = next(it, None)
            if nxt is not None:
                pending.append(submit(nxt))


def _run_threads(study: Study, todo: List[int], workers, address, ray_init) -> Iterable[Dict[str, Any]]:
    n = workers or _default_workers()
    with cf.ThreadPoolExecutor(max_workers=n) as pool:
        yield from _windowed(
            todo, 2 * n,
            lambda i: pool.submit(_execute, study.trial, i, study.trial_inputs(i)),
            lambda pending: cf.wait(pending, return_when=cf.FIRST_COMPLETED),
            lambda f: f.result(),
        )


@contextlib.contextmanager
def ray_session(workers: Optional[int] = None, address: Optional[str] = None, ray_init=None):
    """Ray, initialised here unless it already is (then left running): a local instance with
    ``workers`` CPUs when ``address`` is None, else the cluster at ``address``."""
    try:
        import ray
    except ModuleNotFoundError as e:  # pragma: no cover - depends on the environment
        raise RuntimeError("backend='ray' needs Ray: pip install 'ray>=2.9'") from e
    if ray.is_initialized():
        yield ray
        return
    kw = dict(ray_init or {})
    kw.setdefault("include_dashboard", False)
    kw.setdefault("log_to_driver", False)
    if address is not None:
        kw["address"] = address
    else:
        kw.setdefault("num_cpus", workers or _default_workers())
    ray.init(**kw)
    try:
        yield ray
    finally:
        ray.shutdown()


def _run_ray(study: Study, todo: List[int], workers, address, ray_init) -> Iterable[Dict[str, Any]]:
    with ray_session(workers, address, ray_init) as ray:
        task = ray.remote(num_cpus=1, max_retries=0)(_execute)
        cpus = int(ray.cluster_resources().get("CPU", 1))
        yield from _windowed(
            todo, 2 * max(1, workers or cpus),
            lambda i: task.remote(study.trial, i, study.trial_inputs(i)),
            lambda pending: ray.wait(pending, num_returns=1),
            ray.get,
        )


class Progress:
    """One stderr line: trials done (and resumed), rate, ETA, failures so far."""

    def __init__(self, total: int, resumed: int, enabled: bool):
        self.total, self.resumed, self.enabled = total, resumed, enabled
        self.done, self.failed = resumed, 0
        self.t0 = time.perf_counter()
        self.last = 0.0

    def update(self, row: Dict[str, Any]):
        self.done += 1
        if failure(row):
            self.failed += 1
        now = time.perf_counter()
        if self.enabled and (now - self.last > 0.5 or self.done == self.total):
            self.last = now
            ran = self.done - self.resumed
            rate = ran / max(now - self.t0, 1e-9)
            eta = (self.total - self.done) / rate if rate > 0 else float("inf")
            resumed = f" ({self.resumed} resumed)" if self.resumed else ""
            sys.stderr.write(
                f"\rstudy: {self.done}/{self.total} trials{resumed}  {rate:.2f} trials/s  "
                f"ETA {_duration(eta)}  failures {self.failed}   "
            )
            sys.stderr.flush()

    def close(self):
        if self.enabled:
            sys.stderr.write("\n")


def _duration(s: float) -> str:
    if s == float("inf"):
        return "?"
    s = int(round(s))
    return f"{s // 3600}h{s // 60 % 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"


def fault(row) -> bool:
    return bool(row.get("faults")) or bool(row.get("fault"))


def collision(row) -> bool:
    """A transfer met an unexpected contact (complied with or stopped on)."""
    return bool(row.get("collision"))


def no_contact(row) -> bool:
    """The expected contact never came."""
    return row.get("end") == "no-contact"


def failure(row) -> bool:
    """A trial failed: a safety fault, a collision on the transfer, contact lost, no contact, or
    not settled (an erroring trial is not counted: it is reported apart)."""
    if row.get("error"):
        return False
    return (
        fault(row)
        or collision(row)
        or bool(row.get("lost_contact"))
        or no_contact(row)
        or not bool(row.get("settled", True))
    )


@dataclass
class Results:
    """The rows of a run (one per trial, in trial order) and how they were produced."""

    study: Study
    rows: List[Dict[str, Any]]
    backend: str = "threads"
    wall_time_s: float = 0.0
    ran: int = 0

    def table(self):
        """The rows as a ``pyarrow.Table``."""
        from .store import to_table

        return to_table(self.rows)

    def deterministic_rows(self) -> List[Dict[str, Any]]:
        """The rows without their wall times: what the same seed reproduces exactly."""
        return [{k: v for k, v in r.items() if k not in VOLATILE} for r in self.rows]

    def summary(self) -> Dict[str, Any]:
        from .summary import summarise

        return summarise(self.rows, self.study.varied())

    def plots(self, directory) -> List[Path]:
        from .summary import plots

        return plots(self.rows, self.study.varied(), Path(directory))


__all__ = ["Study", "Results", "Progress", "failure", "fault", "collision", "no_contact", "ray_session", "VOLATILE"]
