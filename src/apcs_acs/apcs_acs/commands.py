"""The console scripts of apcs_acs (setup.py ``console_scripts``): each imports its
module only when it runs, with Ctrl-C held until a handler can take it
(``apcs_common.cliargs.Command``)."""

from apcs_common.cliargs import Command

acs = Command('apcs_acs.ros.node:main', node=True)
acs_design = Command('apcs_acs.design:main')
