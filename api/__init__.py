"""The service shell: the HTTP API, the job store, workers and the command line. No physics here."""
