"""The paper reproduced claim by claim (``apcs-reproduce --out DIR``).

One module per figure (``fig5``, ``fig7``, ``fig9``, ``fig11``, ``fig12``); each has
``run(out: Path, quick: bool = False) -> list[Claim]`` that computes its figures, writes its
PNGs into ``out`` and returns one Claim per statement of the paper it checks.
``cli`` gathers them into ``report.md`` and ``report.json``.
"""
