"""Sweeps from Python: :func:`sweep` runs a sweep file (or dict) with the library code of
``diveplane sweep`` and returns its ``runs.parquet`` as a pyarrow Table; :func:`merge_shards`
joins the tables of shards run elsewhere (e.g. as Dask tasks)."""

from __future__ import annotations

import operator
import os
import tempfile
from pathlib import Path
from typing import Any, Iterable, Mapping

from . import _native
from ._native import DiveplaneError


def _shard(shard) -> tuple[int, int]:
    if shard is None:
        return 0, 1
    if isinstance(shard, str):
        k, sep, n = shard.partition("/")
        try:
            if not sep:
                raise ValueError
            return int(k), int(n)
        except ValueError:
            raise DiveplaneError(f"shard must be 'K/N' or (K, N), got {shard!r}") from None
    try:
        k, n = shard
        k, n = int(k), int(n)
    except (TypeError, ValueError):
        raise DiveplaneError(f"shard must be 'K/N' or (K, N), got {shard!r}") from None
    return k, n


def _checked_shard(shard) -> tuple[int, int]:
    # A negative K once reached the native u64 argument and raised OverflowError naming
    # nothing; DiveplaneError is a ValueError.
    k, n = _shard(shard)
    if not (n >= 1 and 0 <= k < n):
        raise DiveplaneError(f"shard must be (K, N) with 0 <= K < N, got {shard!r}")
    return k, n


def _checked_threads(threads):
    # A negative count once raised OverflowError naming no argument.
    if threads is None:
        return None
    try:
        if isinstance(threads, bool):
            raise TypeError
        threads = operator.index(threads)
    except TypeError:
        raise DiveplaneError(f"threads must be an integer between 1 and 1024, got {threads!r}") from None
    if not 1 <= threads <= 1024:
        raise DiveplaneError(f"threads must be between 1 and 1024, got {threads!r}")
    return threads


def _field_for_line(message: str, path: str, text: str) -> str:
    """``PATH:LINE: ...`` as ``PATH: field `KEY`: ...``, KEY the dotted key written at LINE
    of ``text`` (with its table, and ``[i]`` for an array of tables)."""
    prefix = path + ":"
    if not message.startswith(prefix):
        return message
    number, sep, rest = message[len(prefix):].partition(":")
    if not sep or not number.isdigit():
        return message
    lines = text.splitlines()
    line = int(number)
    if not 1 <= line <= len(lines):
        return message
    table, counts = "", {}
    for raw in lines[:line]:
        stripped = raw.strip()
        if stripped.startswith("[["):
            name = stripped.strip("[] ")
            counts[name] = counts.get(name, -1) + 1
            table = f"{name}[{counts[name]}]"
        elif stripped.startswith("["):
            table = stripped.strip("[] ")
    key = lines[line - 1].split("=", 1)[0].strip() if "=" in lines[line - 1] else ""
    field = ".".join(k for k in (table, key) if k)
    if not field:
        return message
    return f"{path}: field `{field}`:{rest}"


def sweep(
    spec: str | os.PathLike | Mapping[str, Any],
    *,
    threads: int | None = None,
    shard: str | tuple[int, int] | None = None,
    out: str | os.PathLike | None = None,
    resume: bool = False,
    base_dir: str | os.PathLike | None = None,
):
    """Runs a Monte-Carlo / grid sweep and returns its rows as a pyarrow Table, the same
    rows (and schema) as the ``runs.parquet`` of ``diveplane sweep``.

    ``spec`` is a sweep file or a dict of its schema (its ``base`` scenario resolves against
    ``base_dir``, default the current working directory). ``threads`` defaults to all
    cores; ``shard=(K, N)`` or ``"K/N"`` runs only the ids with ``id % N == K``.

    Without ``out`` the sweep runs in a temporary folder that is removed afterwards. With
    ``out`` the folder keeps everything ``diveplane sweep --out`` writes (``runs.parquet``,
    ``summary.json``, ``sweep.json``, ``parts/``); it must not hold another sweep's output unless ``resume``.
    Unlike the CLI, Python does not lock ``out``: give each concurrent sweep its own folder.

    Ctrl-C (KeyboardInterrupt) stops the sweep after the batch in flight; with ``out`` every
    finished batch stays there, and ``resume=True`` continues from them.
    """
    try:
        import pyarrow.parquet as pq
    except ImportError as e:
        raise ImportError('sweep() needs pyarrow: pip install "diveplane[arrow]" (or "./python[arrow]" from a clone)') from e
    k, n = _checked_shard(shard)
    threads = _checked_threads(threads)
    if resume and out is None:
        # Without out the sweep runs in a fresh temporary folder: nothing to resume from.
        raise DiveplaneError("resume=True needs out (the folder of the sweep to resume); without out there is nothing to resume")
    with tempfile.TemporaryDirectory(prefix="diveplane-sweep-") as tmp:
        if isinstance(spec, Mapping):
            base = (Path(base_dir) if base_dir is not None else Path.cwd()).absolute()
            spec_path = Path(tmp) / "sweep.toml"
            spec_path.write_text(_native.sweep_dict_to_toml(dict(spec), base))
            dict_name = str(base / "<dict>")
        else:
            spec_path, dict_name = Path(spec), None
        out_dir = Path(out) if out is not None else Path(tmp) / "out"
        try:
            _native.sweep_into(spec_path, out_dir, threads, k, n, resume)
        except DiveplaneError as e:
            if dict_name is None:
                raise
            # Name the dict, not the temporary file it was written to, and the field at the
            # line of that file (a line of a file the caller never saw once stood alone:
            # `<dict>:5:` for `samples = nan`).
            message = _field_for_line(str(e), str(spec_path), spec_path.read_text())
            raise DiveplaneError(message.replace(str(spec_path), dict_name)) from None
        # read_table copies into memory, so the temporary folder can go.
        return pq.read_table(out_dir / "runs.parquet")


def merge_shards(tables: Iterable, total: int | None = None):
    """Merges the tables of a sweep's shards into the single-process sweep's table: rows in
    ``run_id`` order, every id from 0 exactly once (else :class:`DiveplaneError`). Give the
    sweep's ``total`` runs to also catch a missing last shard, which the rows alone cannot show."""
    import numpy as np
    import pyarrow as pa

    try:
        tables = list(tables)
    except TypeError:
        raise DiveplaneError(f"tables must be an iterable of pyarrow Tables, got {type(tables).__name__}") from None
    if not tables:
        raise DiveplaneError("merge_shards needs at least one table")
    for i, t in enumerate(tables):
        # Anything else once raised AttributeError (no .schema) naming no argument.
        if not isinstance(t, pa.Table) or "run_id" not in t.schema.names:
            what = type(t).__name__ if not isinstance(t, pa.Table) else "a Table without a run_id column"
            raise DiveplaneError(f"tables[{i}] must be a pyarrow Table of a sweep's rows, got {what}")
    if total is not None and (isinstance(total, bool) or not isinstance(total, int) or total < 0):
        raise DiveplaneError(f"total must be a non-negative integer, got {total!r}")
    schema = tables[0].schema
    for i, t in enumerate(tables[1:], start=1):
        if not t.schema.equals(schema):
            raise DiveplaneError(f"shard table {i} has other columns than table 0: not the same sweep")
    merged = pa.concat_tables(tables).sort_by("run_id").combine_chunks()
    ids = merged.column("run_id").to_numpy()
    if total is not None and len(ids) != total:
        raise DiveplaneError(f"the shards hold {len(ids)} runs, not the sweep's {total}: a shard is missing or repeated")
    expected = np.arange(len(ids), dtype=ids.dtype)
    if not np.array_equal(ids, expected):
        first = int(np.flatnonzero(ids != expected)[0])
        raise DiveplaneError(
            f"the shards do not hold every run id exactly once: position {first} holds id {int(ids[first])}"
        )
    return merged
