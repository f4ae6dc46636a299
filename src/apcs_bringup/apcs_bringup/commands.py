"""The console scripts of apcs_bringup (setup.py ``console_scripts``): each imports its
module only when it runs, with Ctrl-C held until a handler can take it
(``apcs_common.cliargs.Command``)."""

from apcs_common.cliargs import Command

launch = Command('apcs_bringup.launch:main')
scenario = Command('apcs_bringup.ros.scenario_node:main', node=True)
