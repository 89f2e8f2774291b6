"""Run an experiment's jobs as Ray tasks: an embedded local Ray by default, or an existing cluster.

Each job is two tasks, training then evaluation (the second waits for the first), each asking for one CPU, so
Ray runs one job per core.  A task whose worker dies (killed, out of memory, a lost node) is retried up to
``retries`` times and resumes from the run's ``last.pt``; an exception inside a task is not retried: it is
reported with the job's name.  Workers send their progress (epoch, recent success) to a small actor, so the
display works on a cluster whose files the driver cannot read.  docs/ray.md: cluster set-up.
"""
from __future__ import annotations

import os
import socket
from typing import Any, Dict, List, Optional, Sequence, Tuple

from .config import UserError
from .experiment_jobs import ExperimentJob, ExperimentSettings, LogWatcher, evaluate_job, train_job
from .experiment_progress import DONE, EVALUATING, FAILED, TRAINING, ExperimentProgress

JobResult = Tuple[Optional[Dict[str, Any]], Optional[str]]
"""(metrics, None) for a finished job, (None, 'stage: error') for a failed one."""


def _package_path() -> str:
    """The folder holding the drl_nav package, for the workers' PYTHONPATH on a local Ray."""
    return os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


CONNECT_TIMEOUT_S = 5.0
"""How long :func:`check_reachable` waits for a cluster's head to accept a connection."""


class RayUnavailableError(UserError, RuntimeError):
    """Ray is not installed, or the cluster named by ``--ray-address`` / ``RAY_ADDRESS`` cannot be reached."""


def check_reachable(address: str, timeout_s: float = CONNECT_TIMEOUT_S) -> None:
    """Raise :class:`RayUnavailableError` unless ``address`` (``HOST:PORT``, ``ray://HOST:PORT``) accepts a TCP
    connection: ``ray.init`` would otherwise retry an unreachable head for minutes, printing only warnings.
    ``auto``, ``local`` and an address without a port are left to Ray."""
    host_port = address.split("://", 1)[-1].rstrip("/")
    host, _, port = host_port.rpartition(":")
    if not host or not port.isdigit():
        return
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=timeout_s).close()
    except OSError as error:
        raise RayUnavailableError("cannot reach the Ray cluster at %s (%s): start its head (`ray start --head`), "
                                  "fix --ray-address / RAY_ADDRESS, or leave both out for a local Ray"
                                  % (address, error.strerror or error)) from None


def start_ray(address: Optional[str] = None, num_cpus: Optional[int] = None) -> Any:
    """``ray.init`` for an experiment: ``address`` (or ``RAY_ADDRESS``) joins a cluster, else a local Ray with
    ``num_cpus`` (default: all cores) starts inside this process's session."""
    try:
        import ray
    except ImportError:
        raise RayUnavailableError("the ray backend needs Ray (pip install 'ray[default]'), or use --backend "
                                  "local") from None

    if ray.is_initialized():
        return ray
    address = address or os.environ.get("RAY_ADDRESS") or None
    if address is not None:
        check_reachable(address)
    kwargs: Dict[str, Any] = dict(include_dashboard=False, log_to_driver=False, configure_logging=False)
    if address is None:
        if num_cpus is None and hasattr(os, "sched_getaffinity"):
            num_cpus = len(os.sched_getaffinity(0))  # the cores this process may use, not the host's
        # Local workers import drl_nav from wherever this process does (a source checkout or a devel space).
        paths = [_package_path()] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
        kwargs.update(num_cpus=num_cpus, runtime_env={"env_vars": {"PYTHONPATH": os.pathsep.join(paths)}})
    ray.init(address=address, **kwargs)
    return ray


def _remote_functions(ray: Any, retries: int) -> Tuple[Any, Any, Any]:
    @ray.remote(num_cpus=0)
    class ProgressBoard:
        """Collects (job, state or epoch) reports from the workers for the driver's display."""

        def __init__(self) -> None:
            self.reports: List[Tuple[str, str, Any]] = []

        def report(self, name: str, kind: str, value: Any) -> None:
            self.reports.append((name, kind, value))

        def take(self) -> List[Tuple[str, str, Any]]:
            reports, self.reports = self.reports, []
            return reports

    @ray.remote(num_cpus=1, max_retries=retries, retry_exceptions=False)
    def train_task(job: ExperimentJob, settings: ExperimentSettings, board: Any) -> str:
        board.report.remote(job.name, "state", TRAINING)
        with LogWatcher(job.run_dir(settings), lambda p: board.report.remote(job.name, "epoch", p)):
            return train_job(job, settings)

    @ray.remote(num_cpus=1, max_retries=retries, retry_exceptions=False)
    def evaluate_task(job: ExperimentJob, settings: ExperimentSettings, board: Any, trained: str) -> Dict:
        board.report.remote(job.name, "state", EVALUATING)
        return evaluate_job(job, settings)

    return ProgressBoard, train_task, evaluate_task


def run_jobs_on_ray(jobs: Sequence[ExperimentJob], settings: ExperimentSettings, progress: ExperimentProgress,
                    address: Optional[str] = None, retries: int = 1, num_cpus: Optional[int] = None,
                    poll_s: float = 1.0) -> Dict[str, JobResult]:
    """Run every job on Ray; return {job name: (metrics, error)}.  A Ray this call started is shut down."""
    try:
        import ray as ray_module
    except ImportError:
        ray_module = None  # start_ray says what to do
    started = ray_module is None or not ray_module.is_initialized()
    ray = start_ray(address, num_cpus)
    try:
        return _run(ray, jobs, settings, progress, retries, poll_s)
    finally:
        if started:
            ray.shutdown()


def _run(ray: Any, jobs: Sequence[ExperimentJob], settings: ExperimentSettings, progress: ExperimentProgress,
         retries: int, poll_s: float) -> Dict[str, JobResult]:
    board_class, train_task, evaluate_task = _remote_functions(ray, retries)
    board = board_class.remote()
    pending: Dict[Any, Tuple[ExperimentJob, str]] = {}
    for job in jobs:
        trained = train_task.remote(job, settings, board)
        pending[trained] = (job, "train")
        pending[evaluate_task.remote(job, settings, board, trained)] = (job, "evaluate")
    results: Dict[str, JobResult] = {}
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1, timeout=poll_s)
        for name, kind, value in ray.get(board.take.remote()):
            if results.get(name) is None and kind == "state":
                progress.set_state(name, value)
            elif kind == "epoch":
                progress.set_epoch(name, value)
        for ref in ready:
            job, stage = pending.pop(ref)
            try:
                value = ray.get(ref)
            except Exception as error:  # a task's exception, a dead worker, a lost node: reported by name
                if job.name not in results:  # the evaluation of a failed training fails too: report the first
                    message = "%s: %s" % (stage, _short_error(error))
                    results[job.name] = (None, message)
                    progress.set_state(job.name, FAILED, message)
                continue
            if stage == "evaluate" and job.name not in results:
                results[job.name] = (value, None)
                progress.set_state(job.name, DONE)
        progress.draw()
    return results


def _short_error(error: BaseException) -> str:
    """The last line of a Ray error (its cause), not the whole remote traceback."""
    cause = getattr(error, "cause", None)
    if cause is not None and not isinstance(cause, type(error)):
        return "%s: %s" % (type(cause).__name__, cause)
    lines = [line for line in str(error).strip().splitlines() if line.strip()]
    return "%s: %s" % (type(error).__name__, lines[-1] if lines else "")
