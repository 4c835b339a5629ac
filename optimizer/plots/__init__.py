"""Plots written with results and by the CLI (matplotlib, Agg backend)."""
