"""The console scripts of apcs_sensors (setup.py ``console_scripts``): each imports its
module only when it runs, with Ctrl-C held until a handler can take it
(``apcs_common.cliargs.Command``)."""

from apcs_common.cliargs import Command

sensors = Command('apcs_sensors.ros.node:main', node=True)
