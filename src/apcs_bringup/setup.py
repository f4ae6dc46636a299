"""Install script of apcs_bringup (ament_python): pip or colcon; see README "Layout".

pip puts the console scripts in the environment's bin; colcon, honouring setup.cfg, in
install/apcs_bringup/lib/apcs_bringup/ where ros2 run looks.
"""

from setuptools import find_packages, setup

package_name = 'apcs_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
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
            'apcs-launch = apcs_bringup.launch:main',
            'apcs-scenario = apcs_bringup.ros.scenario_node:main',
        ],
        # the node's pure core for each console script (apcs-launch --engine inprocess)
        'apcs.cores': [
            'apcs-scenario = apcs_bringup.scenario:ScenarioCore',
        ],
    },
)
