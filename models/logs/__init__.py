"""Logged data: import of damper logs, math channels, model validation, road identification.

Layers: :mod:`.units`, :mod:`.readers` and :mod:`.channel_map` read a file,
:mod:`.log` puts it on a uniform grid in SI, :mod:`.channels` derives the math
channels, :mod:`.validation` sets the log beside the quarter-car model,
:mod:`.road_id` identifies the road, :mod:`.synthetic` writes logs from the model
(for tests and demonstrations) and :mod:`.report` holds the one-call entry points
of the CLI and the API. See docs/logged-data.md.
"""
