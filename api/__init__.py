"""The service shell, one sub-package per program; no physics here.

* :mod:`damperopt.api.cli`: the ``damperopt`` command line (parse, one library call, print);
* :mod:`damperopt.api.web`: the HTTP app (FastAPI);
* :mod:`damperopt.api.service`: the job store, the worker supervisor, the job child and
  the nightly runner, shared by the other two.

``cli`` may import ``web`` and ``service``; ``web`` imports ``service`` only; ``service``
imports neither.
"""
