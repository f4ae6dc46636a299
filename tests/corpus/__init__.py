"""The bad-input corpus, one module per kind of input; each has ``CASES`` (tests/badinput.py)."""
