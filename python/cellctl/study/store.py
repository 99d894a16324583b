"""A study's directory: rows written as they arrive, so a killed study keeps what it finished.

Layout::

    OUT/study.json             the study (and its fingerprint: a resume must be the same study)
    OUT/trials/part-*.parquet  the rows, a part every ``flush_every`` rows or ``flush_s`` seconds;
                               each written to a temporary name and renamed, so a part is whole
                               or absent whatever moment the process dies
    OUT/results.parquet        every row in trial order, once the run is complete
    OUT/summary.json, summary.md, *.png   the summary and its plots (``python -m cellctl.study``)
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any, Dict, List


def to_table(rows: List[Dict[str, Any]]):
    """Rows as a ``pyarrow.Table``: every key of every row a column (missing = null), each
    column's type inferred from all its values (not from the first row)."""
    import pyarrow as pa

    keys: Dict[str, None] = {}
    for r in rows:
        keys.update(dict.fromkeys(r))
    return pa.table({k: pa.array([r.get(k) for r in rows]) for k in keys})


class StudyDirError(ValueError):
    """The output directory holds something else than this study's rows."""


class Store:
    def __init__(self, out: Path, study, flush_every: int = 32, flush_s: float = 2.0):
        try:
            import pyarrow  # noqa: F401
        except ModuleNotFoundError as e:  # pragma: no cover - depends on the environment
            raise RuntimeError("writing a study to a directory needs pyarrow: pip install pyarrow") from e
        if flush_every < 1:
            raise ValueError(f"flush_every={flush_every!r}: expected >= 1")
        self.out, self.flush_every, self.flush_s = out, flush_every, flush_s
        self.parts = out / "trials"
        self.parts.mkdir(parents=True, exist_ok=True)
        meta = out / "study.json"
        fp = study.fingerprint()
        if meta.exists():
            try:
                have = json.loads(meta.read_text())["fingerprint"]
            except (ValueError, KeyError) as e:
                raise StudyDirError(f"{meta}: not a study's description ({e})") from e
            if have != fp:
                raise StudyDirError(
                    f"{out}: holds another study (fingerprint {have}, this one {fp}): "
                    "choose another output directory or remove it"
                )
        else:
            tmp = meta.with_suffix(".json.tmp")
            tmp.write_text(json.dumps({"fingerprint": fp, "study": study.describe()}, indent=2, default=str))
            os.replace(tmp, meta)
        self.buffer: List[Dict[str, Any]] = []
        self.last_flush = time.monotonic()
        self.seq = len(list(self.parts.glob("part-*.parquet")))

    def rows(self) -> List[Dict[str, Any]]:
        """Every row of the complete parts (a row seen twice is kept once)."""
        import pyarrow.parquet as pq

        seen: Dict[int, Dict[str, Any]] = {}
        for p in sorted(self.parts.glob("part-*.parquet")):
            try:
                table = pq.read_table(p)
            except Exception as e:  # a part is renamed into place whole, so this is outside damage
                raise StudyDirError(f"{p}: unreadable part ({e}); remove it to run its trials again") from e
            for r in table.to_pylist():
                seen.setdefault(int(r["trial"]), r)
        return list(seen.values())

    def add(self, row: Dict[str, Any]):
        self.buffer.append(row)
        if len(self.buffer) >= self.flush_every or time.monotonic() - self.last_flush >= self.flush_s:
            self.flush()

    def flush(self):
        if not self.buffer:
            return
        import pyarrow.parquet as pq

        self.seq += 1
        name = self.parts / f"part-{self.seq:06d}-{os.getpid()}.parquet"
        tmp = name.with_suffix(".tmp")
        pq.write_table(to_table(self.buffer), tmp)
        os.replace(tmp, name)
        self.buffer.clear()
        self.last_flush = time.monotonic()

    def close(self):
        self.flush()

    def finish(self, results):
        """Writes ``results.parquet`` (every row in trial order) beside the parts."""
        import pyarrow.parquet as pq

        tmp = self.out / "results.parquet.tmp"
        pq.write_table(to_table(results.rows), tmp)
        os.replace(tmp, self.out / "results.parquet")


__all__ = ["Store", "StudyDirError", "to_table"]
