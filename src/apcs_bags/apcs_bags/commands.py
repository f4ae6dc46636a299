"""The console scripts of apcs_bags (setup.py ``console_scripts``): each imports its
module only when it runs, with Ctrl-C held until a handler can take it
(``apcs_common.cliargs.Command``)."""

from apcs_common.cliargs import Command

record = Command('apcs_bags.ros.recorder_node:main', node=True)
pointing = Command('apcs_bags.pointing:main')
replay = Command('apcs_bags.ros.replay_node:main')
bag_salvage = Command('apcs_bags.salvage:main')
analyze = Command('apcs_bags.analyze:main')
