"""The job pipeline as named steps, each a function with a typed input and output.

Per search problem (:func:`optimizer.evaluate.problems_for`)::

    search            Problem            -> Searched        the weighted optimum
    scenario_optima   Searched           -> Optima          each objective scenario's optimum
    interval_lines    Searched, Optima   -> Lines           1-D lines through each optimum, intervals
    refine            Searched, Optima, Lines -> Optima     sub-grid optima (grid search)
    windows           Searched, Optima   -> axle windows    envelope shrunk to the feasible part

then, over the job (:mod:`.problems` collects the problems into :class:`JobOptima`)::

    final_batch       JobOptima          -> FinalRuns       baseline, recommendation, scenario optima
    constraints       JobOptima, FinalRuns -> Constraints  constraint scenarios; every limit at the
                                                          recommendation and the window corners
    report            all of the above   -> JobResult, RevalvingSpec

:func:`optimizer.run.run_job` runs them in that order and writes the outputs.
"""

from damperopt.optimizer.pipeline.context import JobFailed, Progress, RunContext
from damperopt.optimizer.pipeline.final import Constraints, FinalRuns, constraints, final_batch
from damperopt.optimizer.pipeline.intervals import Lines, interval_lines
from damperopt.optimizer.pipeline.optima import Optima, refine, scenario_optima
from damperopt.optimizer.pipeline.problems import JobOptima, ProblemResult, collect, solve_problem
from damperopt.optimizer.pipeline.report import Report, report
from damperopt.optimizer.pipeline.search import Searched, search
from damperopt.optimizer.pipeline.windows import windows

__all__ = ["RunContext", "Progress", "JobFailed", "Searched", "search", "Optima", "scenario_optima", "refine",
           "Lines", "interval_lines", "windows", "ProblemResult", "JobOptima", "solve_problem", "collect",
           "FinalRuns", "final_batch", "constraints", "Constraints", "Report", "report"]
