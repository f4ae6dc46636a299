"""The console scripts of apcs_viewer (setup.py ``console_scripts``): each imports its
module only when it runs, with Ctrl-C held until a handler can take it
(``apcs_common.cliargs.Command``)."""

from apcs_common.cliargs import Command

view = Command('apcs_viewer.ros.node:main', node=True)
