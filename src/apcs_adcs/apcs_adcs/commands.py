"""The console scripts of apcs_adcs (setup.py ``console_scripts``): each imports its
module only when it runs, with Ctrl-C held until a handler can take it
(``apcs_common.cliargs.Command``)."""

from apcs_common.cliargs import Command

adcs = Command('apcs_adcs.ros.node:main', node=True)
adcs_design = Command('apcs_adcs.design_cli:main')
mirror_pd = Command('apcs_adcs.ros.mirror_node:main', node=True)
