"""The web program: the FastAPI app (``create_app``), its routes, HTTP schemas and dependencies.

Imports the job service (:mod:`damperopt.api.service`: store, settings, the job
contract); never the command line.
"""
