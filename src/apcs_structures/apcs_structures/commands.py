"""The console scripts of apcs_structures (setup.py ``console_scripts``): each imports its
module only when it runs, with Ctrl-C held until a handler can take it
(``apcs_common.cliargs.Command``)."""

from apcs_common.cliargs import Command

fe = Command('apcs_structures.cli:main')
