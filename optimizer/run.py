"""Running an optimisation job: the pipeline's steps in order, then the outputs.

:func:`run_job` is the one entry point the CLI (``damperopt optimise``), the
service's workers and nightly runs call. The steps (search, scenario optima,
interval lines, refinement, windows, final batch, constraints, report) are the
functions of :mod:`optimizer.pipeline`; this module runs them and writes
``result.json`` (the :class:`~optimizer.result.JobResult` document),
``revalving.{csv,json,md}`` and the plots into an output folder, each file
atomically (:mod:`damperopt.jsonio`), and returns the result document.
"""

from __future__ import annotations

import time
from importlib import metadata
from pathlib import Path
from typing import Callable

from damperopt.jsonio import write_json_atomic, write_text_atomic
from damperopt.optimizer.evaluate import problems_for
from damperopt.optimizer.jobs import Job, count_evaluations
from damperopt.optimizer.pipeline import (JobFailed, Progress, Report, RunContext, collect, constraints,
                                          final_batch, report, solve_problem)
from damperopt.optimizer.result import write_result

__all__ = ["run_job", "package_version", "JobFailed"]


def package_version() -> str:
    try:
        return metadata.version("damperopt")
    except metadata.PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "0+unknown"


def run_job(job: Job, out_dir: str | Path | None = None, progress: Callable[[int, int, str], None] | None = None,
            n_jobs: int = 1, backend: str = "loky", scheduler: str | None = None,
            cache_dir: str | Path | None = None, plots: bool = True) -> dict:
    """Run an optimisation job.

    Parameters
    ----------
    job : Job
        A validated job (:func:`optimizer.jobs.parse_job`).
    out_dir : path, optional
        Folder for ``result.json``, ``revalving.*`` and the plots (created).
    progress : callable, optional
        ``progress(done, total, message)``; ``total`` is the job's evaluation count.
    n_jobs : int
        joblib workers for the batches.
    backend : {"loky", "dask"}
        joblib backend; ``dask`` needs ``scheduler`` (a dask.distributed address).
    cache_dir : path, optional
        joblib.Memory folder for evaluations (keyed by spec and package version).
    plots : bool
        Write the plots.

    Returns
    -------
    dict
        The result document: :class:`~optimizer.result.JobResult` as plain JSON types.

    Raises
    ------
    JobFailed
        No parameter set of a problem meets the constraints.
    """
    if backend == "dask":
        import joblib

        from damperopt.errors import InputError

        try:
            from dask.distributed import Client
        except ImportError:
            raise InputError("backend = 'dask': dask.distributed is not installed; install the dask extra: "
                             "pip install 'damperopt[dask]' (or pip install -e '.[dask]' in a clone)",
                             field="backend") from None
        if not scheduler:
            raise InputError("backend = 'dask': give the scheduler address (--scheduler tcp://host:8786)")
        with Client(scheduler), joblib.parallel_config(backend="dask"):
            return _run(job, out_dir, progress, max(n_jobs, 2), "dask", cache_dir, plots)
    return _run(job, out_dir, progress, n_jobs, backend, cache_dir, plots)


def _run(job: Job, out_dir, progress, n_jobs: int, backend: str, cache_dir, plots: bool) -> dict:
    t_start = time.perf_counter()
    version = package_version()
    memory = None
    if cache_dir is not None:
        import joblib

        memory = joblib.Memory(Path(cache_dir) / f"damperopt-{version}", verbose=0)
    ctx = RunContext.of(job, memory, n_jobs, backend, Progress(progress, count_evaluations(job)))
    results = []
    for problem in problems_for(job):
        results.append(solve_problem(ctx, problem))
        ctx.progress.advance(results[-1].evaluations)
    optima = collect(ctx, results)
    final = final_batch(ctx, optima)
    rep = report(ctx, optima, final, constraints(ctx, optima, final), version, time.perf_counter() - t_start)
    if out_dir is not None:
        rep = _write(Path(out_dir), ctx, optima, final, rep, plots, t_start)
    ctx.progress.done()
    return rep.result.to_document()


def _write(out: Path, ctx: RunContext, optima, final, rep: Report, plots: bool, t_start: float) -> Report:
    """Write the plots, the revalving files and ``result.json`` into ``out``; the report with
    its artifacts and the elapsed time at writing."""
    out.mkdir(parents=True, exist_ok=True)
    artifacts: list[str] = []
    if plots:
        from damperopt.optimizer.plots.results import write_result_plots

        artifacts = write_result_plots(out, ctx.job, ctx.base, final.recommended, optima.lines,
                                       rep.result.to_document(), final.member(0), final.member(1))
    from damperopt.optimizer.revalving import revalving_sheet

    revalving = rep.revalving
    sheet = revalving_sheet(rep.result.to_document())   # the supplier's sheet, from result.json's own numbers
    write_text_atomic(out / "revalving.csv", sheet.to_csv())
    write_text_atomic(out / "revalving.json", sheet.to_json())
    write_text_atomic(out / "revalving.md",
                      sheet.to_markdown("damper_curves.png" if "damper_curves.png" in artifacts else None))
    sheet.to_pdf(out / "revalving.pdf")
    result = rep.result.model_copy(update={"artifacts": artifacts + ["revalving.pdf"],
                                           "elapsed_s": round(time.perf_counter() - t_start, 3)})
    write_result(out / "result.json", result)
    return Report(result, revalving)
