"""damperopt: damper-setting optimisation for race cars.

The installed package has one top-level name, ``damperopt``. Its layers, each
importing only the ones below it::

    damperopt.api        the command line, the web app and the job service
    damperopt.optimizer  jobs, searches, windows, revalving specifications, plots
    damperopt.models     vehicle file, damper laws, ride and handling models
    damperopt.roads      ISO 8608 roads, events, wheel inputs
    damperopt (core)     errors, the spec base, strict JSON, atomic writes, hashing

In the source tree the layers keep their own top-level folders (``models/``,
``roads/``, ``optimizer/``, ``api/``); ``pyproject.toml`` maps them under
``damperopt``.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("damperopt")
except PackageNotFoundError:  # pragma: no cover - running from a tree without metadata
    __version__ = "0+unknown"

__all__ = ["__version__"]
