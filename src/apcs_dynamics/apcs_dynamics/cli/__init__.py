"""Command-line entry points of apcs_dynamics."""
