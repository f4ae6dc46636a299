"""apcs-reproduce --out DIR: every claim of the paper, figures and a report (in progress)."""
