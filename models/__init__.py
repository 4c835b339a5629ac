"""Vehicle description, damper laws, ride and handling models, linear analysis, scenarios, metrics."""
