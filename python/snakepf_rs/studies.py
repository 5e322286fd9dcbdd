"""Parameter studies in one call: a grid, pairs or random samples of scenario fields, run in
this process, on a process pool or on a Dask or Ray cluster, kept in a store that resumes.

::

    import snakepf_rs as sp
    study = sp.sweep(sp.paper_scenario(), {"robot.ct": [1, 2, 4], "robot.cn": [10, 20, 40]},
                     store="runs/friction")
    study.table                    # pandas DataFrame: one row per case
    study.result(4)                # case 4's SimulationResult
    study.figure("final_cross_track")

**Cases.** ``over`` maps dotted scenario paths (those error messages use: ``"robot.ct"``,
``"controller.joint_control.gamma[0]"``, ``"robot.ground.viscous.ct"``, ``"robot.n_links"``) to
values. ``mode="grid"`` (default) takes every combination, the first path outermost;
``mode="zip"`` pairs the lists, which must have one length. ``samples=n`` draws ``n`` cases
instead: each path's value is a distribution, ``{"uniform": [lo, hi]}``,
``{"log_uniform": [lo, hi]}`` (``0 < lo``) or ``{"normal": [mean, sd]}``, or a list to choose
from uniformly, drawn path by path from ``numpy.random.default_rng(seed)`` (the same cases on any
machine: numpy's generator streams, and ``math.exp``/``math.log`` for the log-uniform, not
numpy's CPU-dispatched ones). A path may go through ``robot.ground.viscous`` on a robot given by
``ct`` and ``cn`` (the same ground). Changing ``robot.n_links`` resizes the per-joint lists and
the initial state whose entries are all equal (the joints' part of ``initial.q``, ``qd``);
others must be swept with it.

Every case is made into a complete scenario and validated before any run starts: a bad path, an
empty list, zipped lists of different lengths, a bad distribution or a value the scenario
rejects raises :class:`~snakepf_rs.ConfigError` naming the dotted path and the case.

**Where it runs.** ``executor=None`` runs the cases in this process on the Rust batch's threads
(:func:`~snakepf_rs.simulate_batch`, ``threads`` of them, default one per core), in batches of
``chunk_size`` (default eight per thread: enough that the threads stay busy, few enough that a
stopped sweep loses little). ``executor=`` takes any ``concurrent.futures.Executor``: a
``ProcessPoolExecutor``, ``dask.distributed.Client(...).get_executor()``, or one's own; or
``"ray"``: the cases become ``ray.remote`` tasks on the cluster ``ray.init`` connected to (a
local one if none), whose ``ObjectRef.future()`` are ``concurrent.futures`` futures. Cases are
sent in chunks (``chunk_size``, default: the cases over 32, at least 1 and at most 16), so that
scheduling costs little next to short runs; each chunk runs as one single-threaded batch on its
worker.

**The store.** ``store=`` a directory: each case is written to ``cases/<key>.npz`` as soon as its
batch or chunk ends, atomically (a temporary file, then a rename), keyed by the SHA-256 of its complete
scenario document and the library version; ``sweep.json`` records the specification. Calling
``sweep`` again with the same store runs only the cases not stored yet: an interrupted or killed
sweep (Ctrl-C, SIGKILL, a lost worker) continues where it stopped, a truncated or corrupt case
file is rerun, and a changed base scenario (or another version) changes every key, so nothing
stale is reused.

With an executor, the results come back to the calling process, which writes them. For a large
study that is the bottleneck (a 1000 s paper run is a 6 MB case at the default output interval):
``workers_write=True`` has each worker write its cases to the store itself and send back only
their summaries. The store must then be a directory that every worker and the calling process
share (a shared filesystem); a case the calling process cannot find after its worker wrote it
raises :class:`~snakepf_rs.ConfigError` naming the store.

**Errors.** A case that diverges is a row with its status (``"diverged"``, ``stopped_at``, the
message in ``error``), kept in the store like any other (``errors="record"``, the default);
``errors="raise"`` raises its :class:`~snakepf_rs.SimulationError` once every case has run.
"""

from __future__ import annotations

import concurrent.futures
import copy
import hashlib
import itertools
import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any, Callable, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from snakepf_rs._api import Scenario, SimulationResult, simulate_batch, validate_scenario
from snakepf_rs._errors import ConfigError, SimulationError, SimulationInterrupted
from snakepf_rs._snakepf_rs import __version__

#: The distributions ``samples=`` draws from, with their parameters' names.
DISTRIBUTIONS = {"uniform": ("lo", "hi"), "log_uniform": ("lo", "hi"), "normal": ("mean", "sd")}

#: The store's layout version: part of every key, so a new layout never reads an old one.
STORE_FORMAT = 1

Over = Mapping[str, Any]
#: What a sweep keeps of each case: its summary and its wall time (the arrays stay in the store).
Record = Tuple[Dict[str, Any], Optional[float]]


# ---------------------------------------------------------------------------------------------
# Cases: dotted paths, the grid, the pairs, the samples.


def _parse_path(path: str) -> List[Union[str, int]]:
    """``"controller.joint_control.gamma[2]"`` → ``["controller", "joint_control", "gamma", 2]``."""
    if not isinstance(path, str) or not path:
        raise ConfigError(f"a swept path must be a non-empty dotted string, got {path!r}", "over")
    keys: List[Union[str, int]] = []
    for part in path.split("."):
        name, _, rest = part.partition("[")
        if not name:
            raise ConfigError(f"`{path}`: empty name in the dotted path", path)
        keys.append(name)
        while rest:
            index, bracket, rest = rest.partition("]")
            if not bracket or not index.isdigit() or (rest and not rest.startswith("[")):
                raise ConfigError(f"`{path}`: a list entry is written name[i]", path)
            keys.append(int(index))
            rest = rest[1:]
    return keys


def _set(scenario: Dict[str, Any], path: str, value: Any) -> None:
    """Sets the field at ``path`` of ``scenario``; every step but the last must exist (a
    dict's last key may be new: validation then says whether it is a field)."""
    keys = _parse_path(path)
    robot = scenario.get("robot")
    if keys[:3] == ["robot", "ground", "viscous"] and isinstance(robot, dict) and "ground" not in robot:
        if "ct" in robot and "cn" in robot:
            robot["ground"] = {"viscous": {"ct": robot.pop("ct"), "cn": robot.pop("cn")}}
    node: Any = scenario
    for depth, key in enumerate(keys[:-1]):
        where = _spelled(keys[: depth + 1])
        if isinstance(key, int):
            if not isinstance(node, list) or key >= len(node):
                raise ConfigError(f"`{path}`: `{where}` is not an entry of the scenario", path)
        elif not isinstance(node, dict) or key not in node:
            raise ConfigError(f"`{path}`: the scenario has no `{where}`", path)
        node = node[key]
    last = keys[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise ConfigError(f"`{path}`: `{path}` is not an entry of the scenario", path)
    elif not isinstance(node, dict):
        raise ConfigError(f"`{path}`: `{_spelled(keys[:-1])}` is not a table of fields", path)
    node[last] = value


def _spelled(keys: Sequence[Union[str, int]]) -> str:
    text = ""
    for key in keys:
        text += f"[{key}]" if isinstance(key, int) else (f".{key}" if text else key)
    return text


def _plain(value: Any) -> Any:
    """A NumPy scalar or array as the plain Python value a scenario document holds."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


def _values(path: str, values: Any) -> List[Any]:
    if isinstance(values, (str, bytes, Mapping)) or not hasattr(values, "__iter__"):
        raise ConfigError(f"`{path}`: give a list of values to sweep, got {values!r}", path)
    values = [_plain(v) for v in values]
    if not values:
        raise ConfigError(f"`{path}`: an empty list of values", path)
    return values


def _draw(path: str, spec: Any, n: int, rng: np.random.Generator) -> List[Any]:
    """``n`` values of ``path`` from its distribution (or list) ``spec``."""
    if isinstance(spec, Mapping):
        if len(spec) != 1 or next(iter(spec)) not in DISTRIBUTIONS:
            raise ConfigError(
                f"`{path}`: a distribution is one of {{'uniform': [lo, hi]}}, {{'log_uniform': [lo, hi]}}, "
                f"{{'normal': [mean, sd]}}, got {dict(spec)!r}",
                path,
            )
        ((kind, parameters),) = spec.items()
        parameters = [_plain(p) for p in (parameters if isinstance(parameters, (list, tuple)) else [parameters])]
        if len(parameters) != 2 or not all(isinstance(p, (int, float)) and math.isfinite(p) for p in parameters):
            names = " and ".join(DISTRIBUTIONS[kind])
            raise ConfigError(f"`{path}`: {kind} takes two finite numbers, {names}, got {parameters!r}", path)
        a, b = (float(p) for p in parameters)
        if kind == "normal":
            if b < 0:
                raise ConfigError(f"`{path}`: normal's sd must be >= 0, got {b}", path)
            return [float(v) for v in rng.normal(a, b, n)]
        if not a < b or (kind == "log_uniform" and a <= 0):
            bound = "0 < lo < hi" if kind == "log_uniform" else "lo < hi"
            raise ConfigError(f"`{path}`: {kind} needs {bound}, got [{a}, {b}]", path)
        if kind == "uniform":
            return [float(v) for v in rng.uniform(a, b, n)]
        low, high = math.log(a), math.log(b)
        return [math.exp(low + (high - low) * float(u)) for u in rng.random(n)]
    choices = _values(path, spec)
    return [choices[int(i)] for i in rng.integers(0, len(choices), n)]


def cases(over: Over, mode: str = "grid", samples: Optional[int] = None, seed: int = 0) -> List[Dict[str, Any]]:
    """The cases of a sweep, each a ``{path: value}`` dict in ``over``'s order (see the module's
    documentation for ``mode``, ``samples`` and ``seed``)."""
    if not isinstance(over, Mapping) or not over:
        raise ConfigError("`over` must map at least one dotted scenario path to its values", "over")
    paths = list(over)
    for path in paths:
        _parse_path(path)
    if samples is not None:
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise ConfigError(f"`samples` must be a positive integer, got {samples!r}", "samples")
        rng = np.random.default_rng(seed)
        columns = [_draw(path, over[path], samples, rng) for path in paths]
        return [dict(zip(paths, row)) for row in zip(*columns)]
    lists = [_values(path, over[path]) for path in paths]
    if mode == "grid":
        return [dict(zip(paths, combo)) for combo in itertools.product(*lists)]
    if mode == "zip":
        lengths = {path: len(values) for path, values in zip(paths, lists)}
        if len(set(lengths.values())) > 1:
            raise ConfigError(f"mode='zip' pairs lists of one length, got {lengths}", paths[0])
        return [dict(zip(paths, combo)) for combo in zip(*lists)]
    raise ConfigError(f"`mode` must be 'grid' or 'zip', got {mode!r}", "mode")


#: Per-joint lists (``N - 1`` entries) that follow ``robot.n_links`` when their entries are equal.
_PER_JOINT = (("controller", "joint_control", "k"), ("controller", "joint_control", "gamma"))
#: The initial state's vectors, ``N - 1`` joint entries then ``θ_N, p_x, p_y``.
_STATE = (("initial", "q"), ("initial", "qd"))


def _resize(scenario: Dict[str, Any], n_links: Any) -> None:
    """Fits the base's size-dependent lists to a swept ``robot.n_links``: a list whose joint
    entries are all equal takes ``N - 1`` of them; one that differs is left to validation."""
    if isinstance(n_links, bool) or not isinstance(n_links, int) or n_links < 2:
        return  # validation names the bad value
    for keys in _PER_JOINT + _STATE:
        node: Any = scenario
        for key in keys[:-1]:
            node = node.get(key) if isinstance(node, dict) else None
        if not isinstance(node, dict) or not isinstance(node.get(keys[-1]), list):
            continue
        values = node[keys[-1]]
        joints, tail = (values[:-3], values[-3:]) if keys in _STATE else (values, [])
        if joints and all(v == joints[0] for v in joints):
            node[keys[-1]] = [joints[0]] * (n_links - 1) + tail


def scenario_of(base: Scenario, case: Mapping[str, Any]) -> Scenario:
    """``base`` with the case's values set: the complete, validated scenario of the case."""
    scenario = copy.deepcopy(dict(base))
    if "robot.n_links" in case:
        _resize(scenario, case["robot.n_links"])
    for path, value in case.items():
        _set(scenario, path, value)
    return validate_scenario(scenario)


def case_key(scenario: Scenario) -> str:
    """The store's key of a complete scenario: SHA-256 of its canonical JSON, the library
    version and the store format."""
    text = json.dumps(scenario, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(f"{text}\n{__version__}\n{STORE_FORMAT}".encode()).hexdigest()


# ---------------------------------------------------------------------------------------------
# Running the chunks.


def run_chunk(
    scenarios: Sequence[Scenario], store: Optional[str] = None, keys: Optional[Sequence[str]] = None
) -> Union[List[SimulationResult], List[Record]]:
    """Runs ``scenarios`` as one single-threaded batch (what each worker does with a chunk) and
    returns every result: a diverged run's partial one, its status in its summary. With
    ``store`` (and each scenario's key), the worker writes the cases there itself and returns
    only their records (summary, wall time)."""
    items = simulate_batch(scenarios, threads=1, errors="return")
    results = [item.result if isinstance(item, SimulationError) else item for item in items]
    if store is None or keys is None:
        return results
    archive = _Store(store)
    for key, result in zip(keys, results):
        archive.save(key, result)
    return [(result.summary(), result.wall_time) for result in results]


#: What :func:`_run_there` submits: a chunk's scenarios and their keys.
Submit = Callable[[Sequence[Scenario], Sequence[str]], "concurrent.futures.Future[Any]"]


def _ray_submit(store: Optional[str]) -> Submit:
    import ray  # an optional extra: imported only when asked for

    if not ray.is_initialized():
        ray.init()
    remote = ray.remote(run_chunk)
    return lambda chunk, keys: remote.remote(list(chunk), store, list(keys)).future()


class _Store:
    """The directory of a sweep's finished cases."""

    def __init__(self, root: Union[str, os.PathLike]) -> None:
        self.root = Path(root)
        self.cases = self.root / "cases"
        self.cases.mkdir(parents=True, exist_ok=True)

    def path(self, key: str) -> Path:
        return self.cases / f"{key}.npz"

    def load(self, key: str) -> SimulationResult:
        """The stored case (its file was found readable by :meth:`record`)."""
        return SimulationResult.load(self.path(key))

    def record(self, key: str) -> Optional[Record]:
        """The stored case's summary and wall time, read without its arrays; ``None`` if the
        file is absent, truncated or unreadable (the case is then rerun)."""
        path = self.path(key)
        if not path.exists():
            return None
        try:
            with np.load(path, allow_pickle=False) as data:
                summary = json.loads(str(data["summary_json"]))
                wall_time = float(data["wall_time"]) if "wall_time" in data else None
            return (summary, wall_time) if isinstance(summary, dict) and "status" in summary else None
        except Exception:  # noqa: BLE001 - any unreadable file is rerun
            return None

    def save(self, key: str, result: SimulationResult) -> None:
        """Writes the case atomically: a temporary file beside it, then a rename."""
        handle, temporary = tempfile.mkstemp(dir=self.cases, suffix=".tmp")
        try:
            with os.fdopen(handle, "wb") as file:
                result.to_npz(file)
            os.replace(temporary, self.path(key))
        except BaseException:
            Path(temporary).unlink(missing_ok=True)
            raise

    def write_specification(self, specification: Dict[str, Any]) -> None:
        handle, temporary = tempfile.mkstemp(dir=self.root, suffix=".tmp")
        with os.fdopen(handle, "w", encoding="utf-8") as file:
            json.dump(specification, file, indent=1, default=_json_default)
        os.replace(temporary, self.root / "sweep.json")


def _chunks(indices: Sequence[int], size: int) -> Iterator[List[int]]:
    for start in range(0, len(indices), size):
        yield list(indices[start : start + size])


# ---------------------------------------------------------------------------------------------
# The result.


def _summary_columns(summary: Mapping[str, Any]) -> Dict[str, Any]:
    """A summary as flat table columns: ``cross_track_at`` as ``cross_track_at_<t>``, the
    ``phi_o`` range as ``phi_o_min``, ``phi_o_max``."""
    columns: Dict[str, Any] = {}
    for key, value in summary.items():
        if key == "cross_track_at":
            for t, e in value:
                columns[f"cross_track_at_{t:g}"] = e
        elif key == "phi_o_range":
            columns["phi_o_min"], columns["phi_o_max"] = value
        else:
            columns[key] = value
    return columns


class SweepResult:
    """What :func:`sweep` computed: ``table`` (a pandas ``DataFrame``, one row per case: the
    swept values under their dotted paths, every summary metric, ``status``, ``stopped_at``,
    ``error``, ``wall_time``), the cases, and each case's full result (:meth:`result`: from
    memory, or read from the store when the sweep has one, so that a large sweep holds only its
    table)."""

    def __init__(self, cases: List[Dict[str, Any]], records: Sequence[Record], load: Callable[[int], SimulationResult], ran: int) -> None:
        import pandas as pd

        self.cases = cases
        """The cases, ``{path: value}`` each, in order."""
        self.ran = ran
        """How many cases this call ran (the others came from the store)."""
        self._load = load
        rows = []
        for case, (summary, wall_time) in zip(cases, records):
            row: Dict[str, Any] = {path: (json.dumps(v) if isinstance(v, (dict, list)) else v) for path, v in case.items()}
            row.update(_summary_columns(summary))
            row["wall_time"] = wall_time
            rows.append(row)
        self.table = pd.DataFrame(rows)
        """One row per case (see the class)."""

    def __len__(self) -> int:
        return len(self.cases)

    def __repr__(self) -> str:
        statuses = self.table["status"].value_counts().to_dict() if len(self.table) else {}
        counted = ", ".join(f"{n} {status}" for status, n in statuses.items())
        return f"SweepResult({len(self)} cases: {counted}; {self.ran} run by this call)"

    def result(self, index: int) -> SimulationResult:
        """Case ``index``'s full :class:`~snakepf_rs.SimulationResult`."""
        if not 0 <= index < len(self.cases):
            raise IndexError(f"case {index} of a sweep of {len(self.cases)} cases")
        return self._load(index)

    def outcome(self, index: int) -> Union[SimulationResult, SimulationError]:
        """Case ``index`` as :func:`~snakepf_rs.simulate_batch` with ``errors="return"`` gives
        it: its result, or for a case that did not complete its
        :class:`~snakepf_rs.SimulationError` (``time``, ``quantity``, and the samples until the
        stop as ``result``)."""
        result = self.result(index)
        summary = result.summary()
        if summary["status"] == "completed":
            return result
        error = SimulationError(summary["error"], summary["stopped_at"], summary.get("diverged_quantity"))
        error.result = result
        return error

    def to_csv(self, path: Union[str, os.PathLike]) -> None:
        """Writes the table as CSV."""
        self.table.to_csv(path, index=False)

    def to_parquet(self, path: Union[str, os.PathLike]) -> None:
        """Writes the table as Parquet (needs pyarrow)."""
        self.table.to_parquet(path, index=False)

    def figure(self, metric: str = "final_cross_track", x: Optional[str] = None, y: Optional[str] = None, *, ax: Any = None) -> Any:
        """A matplotlib Figure of ``metric`` over the swept values: a line over the path ``x``
        (its mean over the other paths at each value), or, with a second path ``y``, a heat
        map of its mean over every ``(x, y)``. Given neither: the first swept path, and the
        second if there is one. ``ax``: draw into these axes."""
        from snakepf_rs.plotting import _pyplot

        paths = list(self.cases[0]) if self.cases else []
        if metric not in self.table:
            raise ConfigError(f"no metric {metric!r} in the table; its columns are {list(self.table.columns)}", "metric")
        if x is None and y is None:
            x, y = paths[0], (paths[1] if len(paths) > 1 else None)
        for name, argument in ((x, "x"), (y, "y")):
            if (name is not None or argument == "x") and name not in paths:
                raise ConfigError(f"{name!r} is not a swept path: {paths}", argument)
        plt = _pyplot()
        fig, ax = (plt.subplots(figsize=(6, 4.5), layout="constrained") if ax is None else (ax.figure, ax))
        table = self.table.copy()
        table[metric] = table[metric].astype(float)
        if y is None:
            line = table.groupby(x, sort=True)[metric].mean()
            ax.plot(line.index, line.values, "o-")
            ax.set_xlabel(x)
            ax.set_ylabel(metric)
        else:
            grid = table.pivot_table(index=y, columns=x, values=metric, aggfunc="mean", sort=True)
            image = ax.imshow(grid.values, origin="lower", aspect="auto", cmap="viridis")
            ax.set_xticks(range(len(grid.columns)), [f"{v:g}" if isinstance(v, float) else str(v) for v in grid.columns])
            ax.set_yticks(range(len(grid.index)), [f"{v:g}" if isinstance(v, float) else str(v) for v in grid.index])
            ax.set_xlabel(x)
            ax.set_ylabel(y)
            fig.colorbar(image, ax=ax, label=metric)
        ax.set_title(f"{metric} over {len(self)} cases")
        return fig


# ---------------------------------------------------------------------------------------------
# The sweep.


def sweep(
    base: Scenario,
    over: Over,
    *,
    mode: str = "grid",
    samples: Optional[int] = None,
    seed: int = 0,
    store: Union[None, str, os.PathLike] = None,
    executor: Union[None, str, concurrent.futures.Executor] = None,
    progress: Union[bool, Callable[[int, int], Any]] = True,
    errors: str = "record",
    threads: Optional[int] = None,
    chunk_size: Optional[int] = None,
    workers_write: bool = False,
) -> SweepResult:
    """Runs ``base`` over every case of ``over`` and returns a :class:`SweepResult`
    (:mod:`snakepf_rs.studies` documents the cases, the executors, the store and the errors).

    ``over``: dotted scenario paths and their values (lists; distributions with ``samples``);
    ``mode``: ``"grid"`` or ``"zip"``; ``samples``, ``seed``: draw that many cases;
    ``store``: a directory that keeps each case and resumes; ``executor``: ``None`` (this
    process), a ``concurrent.futures.Executor`` or ``"ray"``; ``progress``: a progress bar over
    the cases (tqdm, on stderr), or a callable called as ``progress(done, total)``;
    ``errors``: ``"record"`` (a diverged case is a row) or ``"raise"``; ``threads``: the
    in-process batch's threads (default one per core); ``chunk_size``: cases per batch or task;
    ``workers_write``: with a store and an executor, each worker writes its cases to the store
    itself and sends back only their summaries, so that the results do not all pass through
    this process (the store must be a directory every worker and this process share).
    """
    if errors not in ("record", "raise"):
        raise ConfigError(f"`errors` must be 'record' or 'raise', got {errors!r}", "errors")
    if chunk_size is not None and (isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1):
        raise ConfigError(f"`chunk_size` must be a positive integer, got {chunk_size!r}", "chunk_size")
    if workers_write and store is None:
        raise ConfigError("workers_write=True needs a store for the workers to write to", "workers_write")
    complete_base = validate_scenario(base)
    specification = cases(over, mode, samples, seed)
    scenarios: List[Scenario] = []
    for number, case in enumerate(specification):
        try:
            scenarios.append(scenario_of(complete_base, case))
        except ConfigError as error:
            field = error.field or next(iter(case))
            raise ConfigError(f"case {number} ({_describe(case)}): {error}", field) from error
    keys = [case_key(s) for s in scenarios]
    records: List[Optional[Record]] = [None] * len(scenarios)
    kept: Dict[int, SimulationResult] = {}
    archive = None if store is None else _Store(store)
    if archive is not None:
        archive.write_specification(
            {"version": __version__, "base": complete_base, "over": dict(over), "mode": mode,
             "samples": samples, "seed": seed, "keys": keys}
        )
        records = [archive.record(key) for key in keys]
    missing = [i for i, r in enumerate(records) if r is None]

    def finished(indices: Sequence[int], chunk_results: Sequence[Any]) -> None:
        for index, item in zip(indices, chunk_results):
            if isinstance(item, SimulationResult):
                records[index] = (item.summary(), item.wall_time)
                if archive is not None:
                    archive.save(keys[index], item)
                else:
                    kept[index] = item
                continue
            # Written by the worker: the file must be here too.
            assert archive is not None
            if archive.record(keys[index]) is None:
                raise ConfigError(
                    f"case {index} ({_describe(specification[index])}): its worker wrote it to {archive.root}, "
                    "which this process cannot read: workers_write needs a store every worker and this "
                    "process share (a shared filesystem)",
                    "store",
                )
            records[index] = item

    def load(index: int) -> SimulationResult:
        return kept[index] if archive is None else archive.load(keys[index])

    bar = _bar(len(scenarios), len(scenarios) - len(missing), progress)
    try:
        if executor is None:
            width = threads or os.cpu_count() or 1
            _run_here(scenarios, missing, threads, chunk_size or 8 * width, finished, bar)
        else:
            remote_store = str(archive.root.resolve()) if archive is not None and workers_write else None
            submit = _ray_submit(remote_store) if executor == "ray" else _submitter(executor, remote_store)
            size = chunk_size or max(1, min(16, math.ceil(len(missing) / 32)))
            _run_there(scenarios, keys, missing, size, submit, finished, bar)
    finally:
        if bar is not None:
            bar.close()
    complete = [r for r in records if r is not None]
    outcome = SweepResult(specification, complete, load, ran=len(missing))
    if errors == "raise":
        for number, (summary, _) in enumerate(complete):
            if summary["status"] != "completed":
                error = SimulationError(
                    f"case {number} ({_describe(specification[number])}): {summary['error']}",
                    summary["stopped_at"],
                    summary.get("diverged_quantity"),
                )
                error.result = load(number)
                raise error
    return outcome


def _describe(case: Mapping[str, Any]) -> str:
    return ", ".join(f"{path} = {value!r}" for path, value in case.items())


def _json_default(value: Any) -> Any:
    """A NumPy value as JSON can hold it; anything else by its ``repr`` (the specification
    file is a record, never read back as input)."""
    return _plain(value) if isinstance(value, (np.ndarray, np.generic)) else repr(value)


class _Reporter:
    """A ``progress(done, total)`` callable behind tqdm's ``n``, ``update`` and ``close``."""

    def __init__(self, report: Callable[[int, int], Any], total: int, initial: int) -> None:
        self.report, self.total, self.n = report, total, initial

    def update(self, count: int) -> None:
        self.n += count
        self.report(self.n, self.total)

    def close(self) -> None:
        pass


def _bar(total: int, initial: int, progress: Union[bool, Callable[[int, int], Any]]) -> Any:
    if callable(progress):
        return _Reporter(progress, total, initial)
    if not progress:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, initial=initial, unit="case", desc="sweeping", delay=1.0)


def _submitter(executor: Any, store: Optional[str]) -> Submit:
    if not hasattr(executor, "submit"):
        raise ConfigError(
            f"`executor` must be None, 'ray' or a concurrent.futures.Executor, got {type(executor).__name__}", "executor"
        )
    return lambda chunk, keys: executor.submit(run_chunk, list(chunk), store, list(keys))


def _run_here(
    scenarios: Sequence[Scenario],
    missing: Sequence[int],
    threads: Optional[int],
    size: int,
    finished: Callable[[Sequence[int], Sequence[SimulationResult]], None],
    bar: Any,
) -> None:
    """The missing cases in this process, in batches of ``size``, each batch stored as it
    ends; Ctrl-C keeps the batch's finished cases and raises."""
    for indices in _chunks(missing, size):
        done_before = bar.n if bar is not None else 0
        try:
            items = simulate_batch(
                [scenarios[i] for i in indices],
                threads=threads,
                errors="return",
                progress=None if bar is None else (lambda done, total: bar.update(done_before + done - bar.n)),
            )
        except SimulationInterrupted as interrupt:
            partial = interrupt.result or []
            complete = [(i, r) for i, r in zip(indices, partial) if r.summary()["status"] == "completed"]
            finished([i for i, _ in complete], [r for _, r in complete])
            raise
        finished(indices, [item.result if isinstance(item, SimulationError) else item for item in items])


def _run_there(
    scenarios: Sequence[Scenario],
    keys: Sequence[str],
    missing: Sequence[int],
    size: int,
    submit: Submit,
    finished: Callable[[Sequence[int], Sequence[Any]], None],
    bar: Any,
) -> None:
    """The missing cases as chunks on an executor, each stored as it comes back; Ctrl-C
    cancels the chunks not started and raises."""
    pending: Dict[concurrent.futures.Future, List[int]] = {}
    try:
        for indices in _chunks(missing, size):
            pending[submit([scenarios[i] for i in indices], [keys[i] for i in indices])] = indices
        for future in concurrent.futures.as_completed(list(pending)):
            indices = pending.pop(future)
            finished(indices, future.result())
            if bar is not None:
                bar.update(len(indices))
    except BaseException:
        for future in pending:
            future.cancel()
        raise


__all__ = ["DISTRIBUTIONS", "SweepResult", "case_key", "cases", "run_chunk", "scenario_of", "sweep"]
