"""Running a sweep: every variant headless, in its own process, on Dask or one after the other.

:func:`run_variant` runs one variant and returns its *record*: plain JSON data holding the
variant, its status and the run's report. It never raises: a variant whose scenario cannot
be built is recorded with status 2, one that crashes or runs past the sweep's timeout with
status 3 (the exit statuses of ``actionframes run``), so one variant never stops a sweep.
:func:`run_isolated` runs it in a child process forked for it, with a hard wall-clock
timeout: what the variant does there (hang inside compiled code, crash the interpreter,
be killed for its memory) ends the child only, and is recorded as that variant's status.

:func:`run_sweep` sends the variants to a local Dask cluster (one single-threaded worker
process per core), to an existing cluster by address, or runs them one after the other
from this process (``workers=1``, no Dask needed); either way each variant runs isolated.
As each finishes, its record is written to
``OUT/reports/<variant>.json`` and its row appended to ``OUT/results.csv`` (both written
so that a reader never sees half a file); at the end ``results.csv`` is rewritten in
variant order and ``map.png`` drawn. A record depends on the variant alone (the reports
hold no wall-clock figures but ``wall_time``), so the results are the same whatever the
workers or the scheduler. Dask reruns a variant whose worker died (up to
``distributed.scheduler.allowed-failures`` times) and each worker loads the compiled
kernels once, before its first variant (:class:`WarmUp`); the variants' processes,
forked from it, inherit them.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import select
import signal
import sys
import time
import traceback
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from actionframes.sweep.definition import Sweep, SweepError, one_line
from actionframes.sweep.table import row

#: Status of a variant, as the exit status of ``actionframes run``.
PASSED, FAILED, REJECTED, CRASHED = 0, 1, 2, 3
#: The figures of each validator that get a column in results.csv.
HEADLINES = {
    "balance": ("fell", "min_cop_margin", "min_com_margin", "max_tilt", "max_slip", "max_lift"),
    "collisions": ("violating_pairs", "max_depth"),
    "tracking": ("max_joint_error", "max_base_error"),
    "goals": ("judged",),
}
RESULTS, REPORTS, MANIFEST, MAP = "results.csv", "reports", "sweep.json", "map.png"


class _Timeout(Exception):
    """Raised from the run's progress callback once a variant has used up its time."""


# ----------------------------------------------------------------------------------------
# one variant (on a worker)
# ----------------------------------------------------------------------------------------
def run_variant(task: Mapping[str, Any]) -> dict[str, Any]:
    """Run one variant; never raises.

    Args:
        task: ``variant`` (id), ``values`` (axis name → value), ``text`` (the scenario
            TOML), ``path`` (the scenario file, for relative paths in it), ``physics``
            and ``timeout`` [s].

    Returns:
        The record: ``variant``, ``values``, ``status`` (0 passed, 1 a check failed, 2 the
        scenario was rejected, 3 crashed or timed out), ``outcome`` (passed, failed, ran,
        rejected, crashed, timeout), ``error`` (one line, or None), ``wall_time`` [s] and
        ``report`` (the run's JSON report, None without one).
    """
    from actionframes.errors import ScenarioError
    from actionframes.run.runner import run
    from actionframes.scenario.definition import parse

    started = time.perf_counter()
    timeout = float(task["timeout"])

    def check_time(_fraction: float) -> None:
        if time.perf_counter() - started > timeout:
            raise _Timeout

    status, outcome, error, report = CRASHED, "crashed", None, None
    try:
        result = run(parse(task["text"], path=task["path"]), physics=bool(task["physics"]), progress=check_time)
        report = result.report
        if not result.physics:
            status, outcome = PASSED, "ran"
        else:
            status, outcome = (PASSED, "passed") if result.passed else (FAILED, "failed")
    except _Timeout:
        outcome, error = "timeout", f"stopped after {timeout:g} s (the sweep's timeout)"
    except ScenarioError as exc:
        status, outcome, error = REJECTED, "rejected", one_line(exc)
    except Exception as exc:  # recorded, never raised: one variant must not stop a sweep
        error = one_line(f"{type(exc).__name__}: {exc}") + f" (at {_where(exc)})"
    return {
        "variant": task["variant"],
        "values": task["values"],
        "status": status,
        "outcome": outcome,
        "error": error,
        "wall_time": time.perf_counter() - started,
        "report": report,
    }


#: How long a sweep tries to reach the scheduler given by ``--scheduler`` (a Dask duration).
CONNECT_TIMEOUT = "10s"

#: Seconds a variant's process gets beyond the sweep's timeout (its own check, between
#: ticks, normally stops it first and reports cleanly) before it is killed.
GRACE = 1.0


def hard_timeout(timeout: float) -> float:
    """The wall-clock time [s] after which a variant's process is killed."""
    return timeout * 1.1 + GRACE


def run_isolated(task: Mapping[str, Any]) -> dict[str, Any]:
    """:func:`run_variant` in a child process forked for this variant (which inherits the
    loaded kernels); never raises.

    The child sends its record back through a pipe. One that sends none is recorded with
    status 3: ``timeout`` when it was still running after :func:`hard_timeout` of the
    sweep's timeout (a hang inside compiled code, which the run's own check between
    ticks never sees; it is killed), ``crashed`` when it died (the signal named: a
    segmentation fault, a SIGKILL as from the out-of-memory killer) or exited without one.
    Without ``os.fork`` (Windows) the variant runs in this process.
    """
    if not hasattr(os, "fork"):  # pragma: no cover - POSIX has fork
        return run_variant(task)
    started = time.perf_counter()
    limit = hard_timeout(float(task["timeout"]))
    for stream in (sys.stdout, sys.stderr):  # nothing buffered is written twice
        stream.flush()
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:  # the variant's process
        code = 1
        try:
            os.close(read_end)
            data = json.dumps(run_variant(task)).encode("utf-8")
            with os.fdopen(write_end, "wb") as fh:
                fh.write(data)
            code = 0
        finally:
            os._exit(code)  # no cleanup of the parent's state (atexit, buffers, Dask's threads)
    os.close(write_end)
    chunks: list[bytes] = []
    timed_out = False
    try:
        while True:
            left = limit - (time.perf_counter() - started)
            if left <= 0:
                timed_out = True
                break
            ready, _, _ = select.select([read_end], [], [], left)
            if ready:
                chunk = os.read(read_end, 1 << 20)
                if not chunk:  # the child closed its end: done, or dead
                    break
                chunks.append(chunk)
    finally:
        os.close(read_end)
        if timed_out:
            _kill(pid)
        _, wait_status = os.waitpid(pid, 0)
    wall = time.perf_counter() - started
    if timed_out:
        return _unfinished(
            task,
            "timeout",
            f"killed after {wall:.3g} s, still running (the sweep's timeout is {float(task['timeout']):g} s)",
            wall,
        )
    if os.WIFSIGNALED(wait_status):
        return _unfinished(task, "crashed", f"its process was killed by {_signal_name(os.WTERMSIG(wait_status))}", wall)
    try:
        record = json.loads(b"".join(chunks).decode("utf-8"))
    except ValueError:
        code = os.WEXITSTATUS(wait_status) if os.WIFEXITED(wait_status) else -1
        return _unfinished(task, "crashed", f"its process exited with status {code} without a result", wall)
    return dict(record)


def _kill(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:  # pragma: no cover - it ended just now
        pass


def _signal_name(number: int) -> str:
    try:
        name = signal.Signals(number).name
    except ValueError:  # pragma: no cover - a real-time signal
        return f"signal {number}"
    what = {
        "SIGSEGV": "a segmentation fault",
        "SIGKILL": "perhaps the out-of-memory killer",
        "SIGABRT": "an abort",
        "SIGBUS": "a bus error",
        "SIGFPE": "a floating-point exception",
    }.get(name)
    return f"{name} ({what})" if what else name


def _unfinished(task: Mapping[str, Any], outcome: str, message: str, wall: float) -> dict[str, Any]:
    """The record of a variant whose process sent no result."""
    return {
        "variant": task["variant"],
        "values": task["values"],
        "status": CRASHED,
        "outcome": outcome,
        "error": message,
        "wall_time": wall,
        "report": None,
    }


def _where(exc: BaseException) -> str:
    frame = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
    return f"{Path(frame.filename).name}:{frame.lineno}" if frame else "?"


def lost(task: Mapping[str, Any], message: str) -> dict[str, Any]:
    """The record of a variant whose run never came back (its worker died, the task was lost)."""
    return {
        "variant": task["variant"],
        "values": task["values"],
        "status": CRASHED,
        "outcome": "crashed",
        "error": message,
        "wall_time": None,
        "report": None,
    }


#: Two tiny runs, one task and several: between them they call the kernels with the argument
#: types a variant will (the solver's Jacobian read-only with one task, a stacked copy with
#: several), so that every compiled version a variant needs is on disk before it runs.
WARM_UP = """
[robot]
name = "humanoid"
[simulation]
duration = 0.004
[[tasks]]
type = "com"
reference = "support"
components = "xy"
"""
WARM_UP_MANY = (
    WARM_UP
    + """
[[tasks]]
type = "pose"
effector = "l_sole"
[[tasks]]
type = "position"
effector = "r_hand_tip"
schedule = [{ time = 0.0, target = [0.25, -0.2, 0.85], duration = 0.004 }]
"""
)
_warmed = False


def warm_up() -> None:
    """Load (or, the first time after installing, compile) the kernels, in a fixed order:
    a few ticks with physics of one task, then of three. Once per process."""
    global _warmed
    from actionframes.run.runner import run
    from actionframes.scenario.definition import parse

    if not _warmed:
        run(parse(WARM_UP), physics=True)
        run(parse(WARM_UP_MANY), physics=True)
        _warmed = True


WARM_UP_NAME = "actionframes-warm-up"


def _has_warm_up(dask_scheduler=None) -> bool:
    return WARM_UP_NAME in getattr(dask_scheduler, "worker_plugins", {})


def _warm_up_plugin():
    from distributed.diagnostics.plugin import WorkerPlugin

    class WarmUp(WorkerPlugin):
        """Each worker, when it starts (and when restarted), loads the kernels once."""

        name = WARM_UP_NAME

        def setup(self, worker) -> None:
            warm_up()

    return WarmUp()


# ----------------------------------------------------------------------------------------
# results.csv and reports/
# ----------------------------------------------------------------------------------------
def columns(sweep: Sweep, physics: bool) -> list[str]:
    """The columns of results.csv: variant, each axis, status, outcome, passed, each
    verdict and its headline figures (with physics), each task's final error, wall time, error."""
    from actionframes.scenario.definition import VALIDATOR_NAMES, parse

    validators: list[str] = []
    tasks: list[str] = []
    for v in sweep.variants:  # every variant: an axis may switch a validator on or off
        s = parse(v.text, path=sweep.scenario_path)
        validators += [n for n in VALIDATOR_NAMES if n in s.validators and n not in validators]
        tasks += [t.name for t in s.tasks if t.name not in tasks]
    validators = [n for n in VALIDATOR_NAMES if n in validators] if physics else []
    cols = ["variant", *(a.name for a in sweep.axes), "status", "outcome", "passed"]
    for name in validators:
        cols += [name, *(f"{name}.{f}" for f in HEADLINES[name])]
    cols += [f"tasks.{t}.final_error" for t in tasks]
    cols += ["wall_time", "error"]
    clash = next((a.name for a in sweep.axes if cols.count(a.name) > 1), None)
    if clash:
        raise SweepError(
            f"{sweep.label}: [[sweep.axes]]: the axis name {clash!r} is also a column of "
            f"{RESULTS}; give the axis another name"
        )
    return cols


def _atomic_write(path: Path, text: str) -> None:
    """Write a file whole: a temporary file beside it, then a rename (atomic on one file system)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _csv_text(rows: Iterable[Sequence[str]]) -> str:
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(rows)
    return buf.getvalue()


def fingerprint(sweep: Sweep, physics: bool) -> str:
    """What a resumed sweep must share with the one that made the folder: variants and physics."""
    h = hashlib.sha256(json.dumps({"physics": physics, "axes": [a.name for a in sweep.axes]}).encode())
    for v in sweep.variants:
        h.update(v.id.encode() + b"\0" + v.text.encode("utf-8") + b"\0")
    return h.hexdigest()


class Results:
    """The output folder: the manifest, one JSON record per variant and results.csv."""

    def __init__(self, out: str | Path, sweep: Sweep, physics: bool, cols: Sequence[str], *, resume: bool):
        self.out = Path(out)
        self.sweep = sweep
        self.columns = list(cols)
        self.records: dict[str, dict[str, Any]] = {}
        stamp = {
            "fingerprint": fingerprint(sweep, physics),
            "sweep": sweep.label,
            "scenario": str(sweep.scenario_path),
            "physics": physics,
            "axes": [{"name": a.name, "key": a.key, "values": list(a.values)} for a in sweep.axes],
            "combine": sweep.combine,
            "variants": len(sweep.variants),
        }
        manifest = self.out / MANIFEST
        if self.out.exists() and not self.out.is_dir():
            raise SweepError(f"{self.out}: --out must be a folder, and this is a file")
        if any(self.out.glob(f"{REPORTS}/*.json")):  # a folder without records is simply reused
            if not resume:
                raise SweepError(
                    f"{self.out}: already holds a sweep's results; pass --resume to finish it, or choose another --out"
                )
            try:
                old = json.loads(manifest.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                old = {}
            if old.get("fingerprint") != stamp["fingerprint"]:
                raise SweepError(
                    f"{self.out}: holds the results of a different sweep (its file, scenario, axes or "
                    f"--no-physics differ); choose another --out"
                )
            self._load_records()
        try:
            (self.out / REPORTS).mkdir(parents=True, exist_ok=True)
            _atomic_write(manifest, json.dumps(stamp, indent=1) + "\n")
        except OSError as exc:
            raise SweepError(f"{self.out}: cannot write the results there: {exc}") from None
        self._rewrite_csv()

    def _load_records(self) -> None:
        ids = {v.id for v in self.sweep.variants}
        for path in sorted((self.out / REPORTS).glob("*.json")):
            if path.stem not in ids:
                continue
            try:
                record = json.loads(path.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                continue  # not a whole record: the variant runs again
            if record.get("status") in (PASSED, FAILED, REJECTED):
                self.records[path.stem] = record

    def pending(self) -> list:
        """The variants without a verdict yet (never run, crashed or timed out)."""
        return [v for v in self.sweep.variants if v.id not in self.records]

    def add(self, record: dict[str, Any]) -> None:
        """Write a variant's record and append its row."""
        text = json.dumps(record, indent=1, allow_nan=False, ensure_ascii=False) + "\n"
        _atomic_write(self.out / REPORTS / f"{record['variant']}.json", text)
        self.records[record["variant"]] = record
        with open(self.out / RESULTS, "a", encoding="utf-8", newline="") as fh:
            fh.write(_csv_text([row(record, self.columns)]))

    def _rewrite_csv(self) -> None:
        rows = [self.columns] + [
            row(self.records[v.id], self.columns) for v in self.sweep.variants if v.id in self.records
        ]
        _atomic_write(self.out / RESULTS, _csv_text(rows))

    def finish(self) -> None:
        """results.csv in variant order."""
        self._rewrite_csv()


# ----------------------------------------------------------------------------------------
# progress
# ----------------------------------------------------------------------------------------
class Progress:
    """``sweep: 37/121 done, 2 failed, 0 crashed, 1:23 left`` on stderr: rewritten in place
    on a terminal, else a line every 10 %."""

    def __init__(self, stream: TextIO, total: int, done: int = 0):
        self.stream = stream
        self.total = total
        self.done = done
        self.new = 0
        self.failed = 0
        self.crashed = 0
        self.started = time.perf_counter()
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.last_tenth = -1

    def count(self, record: Mapping[str, Any]) -> None:
        self.done += 1
        self.new += 1
        self.failed += record["status"] == FAILED
        self.crashed += record["status"] in (REJECTED, CRASHED)
        self.show()

    def line(self) -> str:
        elapsed = time.perf_counter() - self.started
        left = elapsed / self.new * (self.total - self.done) if self.new else math.nan
        eta = "–" if math.isnan(left) else f"{int(left // 60)}:{int(left % 60):02d}"
        return (
            f"sweep: {self.done}/{self.total} done, {self.failed} failed, {self.crashed} crashed, "
            f"{eta} left, {elapsed:.0f} s"
        )

    def show(self) -> None:
        if self.tty:
            self.stream.write("\r" + self.line() + " " * 4)
            if self.done == self.total:
                self.stream.write("\n")
        else:
            tenth = int(10 * self.done / self.total) if self.total else 10
            if tenth == self.last_tenth and self.done != self.total:
                return
            self.last_tenth = tenth
            self.stream.write(self.line() + "\n")
        self.stream.flush()


# ----------------------------------------------------------------------------------------
# the sweep
# ----------------------------------------------------------------------------------------
@dataclass
class SweepResult:
    """What a sweep left: the records of every variant run so far, in variant order, and
    the exit status (3 when a variant crashed or timed out, 2 when one was rejected, 1
    when one failed a check, else 0)."""

    records: list[dict[str, Any]]
    status: int
    out: Path
    map: Path | None = None


def _tasks(sweep: Sweep, variants: Sequence, physics: bool) -> list[dict[str, Any]]:
    return [
        {
            "variant": v.id,
            "values": dict(v.values),
            "text": v.text,
            "path": str(sweep.scenario_path),
            "physics": physics,
            "timeout": sweep.timeout,
        }
        for v in variants
    ]


def _one_by_one(tasks: Sequence[Mapping[str, Any]], done: Callable[[dict], None]) -> None:
    warm_up()  # as on a Dask worker: the variants' processes inherit the loaded kernels
    for task in tasks:
        done(run_isolated(task))


def connect(scheduler: str | None, workers: int | None) -> Any:
    """A Dask client: on the cluster at ``scheduler`` (an address), or on a new local cluster
    of ``workers`` single-threaded worker processes (default: one per core).

    Raises:
        SweepError: Dask is not installed, or the scheduler cannot be reached.
    """
    try:
        import logging

        from distributed import Client, LocalCluster
    except ImportError:
        raise SweepError(
            'Dask is not installed: pip install "actionframes[sweep]" (or --workers 1 to run the '
            "variants one after the other in this process)"
        ) from None
    if scheduler is not None:
        try:
            return Client(scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            raise SweepError(
                f"--scheduler {scheduler}: cannot reach a Dask scheduler there ({one_line(exc)[:200]})"
            ) from None
    cluster = LocalCluster(
        n_workers=workers or os.cpu_count() or 1,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        silence_logs=logging.ERROR,
    )
    return Client(cluster)


def _on_dask(client, tasks: Sequence[Mapping[str, Any]], done: Callable[[dict], None]) -> None:
    from distributed import as_completed

    if not client.run_on_scheduler(_has_warm_up):  # registering again would warm every worker up again
        client.register_plugin(_warm_up_plugin(), name=WARM_UP_NAME)
    token = hashlib.sha256(repr(time.time_ns()).encode()).hexdigest()[:8]
    futures = {}
    for task in tasks:
        fut = client.submit(run_isolated, task, key=f"actionframes-{task['variant']}-{token}", pure=False)
        futures[fut.key] = (fut, task)
    for fut in as_completed([f for f, _ in futures.values()]):
        task = futures.pop(fut.key)[1]
        try:
            record = fut.result()
        except Exception as exc:  # KilledWorker (its worker died every time it ran), a lost task
            record = lost(task, f"{type(exc).__name__}: {one_line(exc)[:300]}")
        fut.release()
        done(record)


def run_sweep(
    sweep: Sweep,
    out: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    physics: bool = True,
    progress: TextIO | None = None,
) -> SweepResult:
    """Run every variant of a sweep (see the module docstring).

    Args:
        sweep: a loaded sweep (:func:`actionframes.sweep.definition.load`).
        out: the output folder (made if missing).
        workers: worker processes of the local cluster (default one per core; at most one
            per variant); 1 runs the variants one after the other from this process, without
            Dask (each still in its own process).
        scheduler: the address of an existing Dask scheduler (``tcp://host:8786``) instead.
        resume: keep the variants ``out`` already has a verdict for, run the others.
        physics: False runs the controller alone (no verdicts).
        progress: the stream of the progress line (None: none).

    Raises:
        SweepError: bad options or output folder, no Dask, an unreachable scheduler.
    """
    if workers is not None and workers < 1:
        raise SweepError(f"--workers must be ≥ 1, got {workers}")
    if workers is not None and scheduler is not None:
        raise SweepError("give --workers (a local cluster) or --scheduler (an existing one), not both")
    if workers is not None:  # more local worker processes than variants would only start and idle
        workers = min(workers, len(sweep.variants))
    from actionframes.sweep.maps import figures_to_map

    cols = columns(sweep, physics)
    figures = figures_to_map(sweep, cols, columns(sweep, True))  # a bad `map` fails before anything is written
    left_out = [m for m in sweep.map if m not in figures]
    if left_out and progress is not None:
        progress.write(f"{MAP}: without physics, {', '.join(left_out)} left out\n")
    in_process = workers == 1 and scheduler is None
    # Kernels compiled in a process can differ in the last bits from the same kernels loaded
    # from numba's disk cache: compile (and cache) them here, before the local workers start,
    # so that they all load the same ones.
    warm_up()
    client = None if in_process else connect(scheduler, workers)  # an unreachable scheduler: nothing written
    try:
        results = Results(out, sweep, physics, cols, resume=resume)
        tasks = _tasks(sweep, results.pending(), physics)
        bar = Progress(progress, len(sweep.variants), len(sweep.variants) - len(tasks)) if progress else None

        def done(record: dict[str, Any]) -> None:
            results.add(record)
            if bar is not None:
                bar.count(record)

        try:
            if tasks and in_process:
                _one_by_one(tasks, done)
            elif tasks:
                _on_dask(client, tasks, done)
        finally:
            results.finish()
    finally:
        if client is not None:
            cluster = client.cluster if scheduler is None else None
            client.close()
            if cluster is not None:
                cluster.close()
    records = [results.records[v.id] for v in sweep.variants if v.id in results.records]
    status = max((r["status"] for r in records), default=0)
    picture = draw_map(sweep, results.records, figures, results.out / MAP, progress)
    return SweepResult(records, status, results.out, picture)


def draw_map(
    sweep: Sweep, records: Mapping[str, Mapping[str, Any]], figures: Sequence[str], path: Path, err: TextIO | None
) -> Path | None:
    """map.png, or None (with a note on ``err``) without matplotlib."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        if err is not None:
            err.write(f'{MAP} not drawn: matplotlib is not installed (pip install "actionframes[sweep]")\n')
        return None
    from actionframes.sweep.maps import draw

    draw(sweep, records, figures, path)
    return path


def summary(result: SweepResult, sweep: Sweep) -> str:
    """Counts by outcome, the variants that crashed, and where the files are."""
    counts: dict[str, int] = {}
    for r in result.records:
        counts[r["outcome"]] = counts.get(r["outcome"], 0) + 1
    lines = [
        f"{sweep.label}: {len(result.records)} of {len(sweep.variants)} variant(s) "
        f"({' × '.join(map(str, sweep.shape))}): " + ", ".join(f"{n} {k}" for k, n in counts.items())
    ]
    bad = [r for r in result.records if r["status"] >= REJECTED]
    for r in bad[:10]:
        lines.append(f"  {r['variant']} {r['outcome']}: {r['error']}")
    if len(bad) > 10:
        lines.append(f"  ... and {len(bad) - 10} more (see {RESULTS})")
    lines.append(
        f"results: {result.out / RESULTS}, reports: {result.out / REPORTS}/"
        + (f", map: {result.map}" if result.map else "")
    )
    return "\n".join(lines)


__all__ = [
    "summary",
    "run_variant",
    "run_isolated",
    "hard_timeout",
    "run_sweep",
    "connect",
    "columns",
    "row",
    "fingerprint",
    "warm_up",
    "lost",
    "Results",
    "Progress",
    "SweepResult",
    "HEADLINES",
    "PASSED",
    "FAILED",
    "REJECTED",
    "CRASHED",
]
