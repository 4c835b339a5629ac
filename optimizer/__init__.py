"""Objectives, constraints, search methods, adjustment windows, revalving specifications, reports."""
