"""Install script of apcs_bringup (ament_python): pip or colcon; see README "Layout".

pip puts the console scripts in the environment's bin; colcon, honouring setup.cfg, in
install/apcs_bringup/lib/apcs_bringup/ where ros2 run looks.
"""

from glob import glob

from setuptools import find_packages, setup

package_name = 'apcs_bringup'
# config/ and launch/ are links to the workspace's ros2_ws/config and ros2_ws/launch: the
# systems, scenarios and campaigns, installed in this package's share (apcs_common.resources
# finds them there, or in the source tree); the plants are apcs_dynamics'
CONFIG = ('systems', 'scenarios', 'campaigns')

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
        *[('share/' + package_name + '/config/' + name, sorted(glob(f'config/{name}/*.*')))
          for name in CONFIG],
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='apcs developers',
    maintainer_email='apcs-dev@example.org',
    description=(
        'Bring-up of an apcs system: apcs-launch and the scenario node.'
    ),
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'apcs-launch = apcs_bringup.commands:launch',
            'apcs-scenario = apcs_bringup.commands:scenario',
        ],
        # the node's pure core for each console script (apcs-launch --engine inprocess)
        'apcs.cores': [
            'apcs-scenario = apcs_bringup.scenario:ScenarioCore',
        ],
    },
)
