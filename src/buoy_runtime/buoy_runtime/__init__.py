"""The one node runtime of the buoy: main loop, parameters, /diagnostics (see the README)."""
