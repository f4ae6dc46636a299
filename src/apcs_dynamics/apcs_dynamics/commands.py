"""The console scripts of apcs_dynamics (setup.py ``console_scripts``): each imports its
module only when it runs, with Ctrl-C held until a handler can take it
(``apcs_common.cliargs.Command``)."""

from apcs_common.cliargs import Command

linear = Command('apcs_dynamics.cli.linear:main')
plant_response = Command('apcs_dynamics.cli.response:main')
dynamics = Command('apcs_dynamics.ros.node:main', node=True)
