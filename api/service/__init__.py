"""The job service: the durable job store, the worker supervisor, the job child process,
the nightly runner and the service settings.

Imports neither the web app nor the command line; the job itself is run through a
:class:`~damperopt.api.service.runner.JobRunner` handed in by the caller.
"""
