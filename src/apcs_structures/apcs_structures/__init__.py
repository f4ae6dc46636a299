"""Flexible structures for apcs (no rclpy).

- ``modalset``: ModalSet, the interface-fixed modal data of one appendage (frequencies,
  damping, P and H about a named origin), the currency between the FE model, the importers,
  the exporters and the plant file.
- ``frame``: a small 3-D frame FE model (Euler-Bernoulli beams, consistent mass).
- ``structures``: representative reflector, boom and solar paddle models built on ``frame``.
- ``checks``: checks of FE modal data from any source (sizes, definite M, normalisation,
  rigid-body modes left in a cantilevered set).
- ``calculix``: CalculiX decks, runs and output files (import of a real FE solver's modes).
- ``ccx_files``: readers of CalculiX .dat, .frd and deck MASS elements (used by ``calculix``).
- ``flex42``: NASA 42's Flex file format, read and write.
"""
