"""Install script of apcs_dynamics (ament_python): pip or colcon; see README "Layout".

pip puts the console scripts in the environment's bin; colcon, honouring setup.cfg, in
install/apcs_dynamics/lib/apcs_dynamics/ where ros2 run looks.
"""

from glob import glob

from setuptools import find_packages, setup

package_name = 'apcs_dynamics'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        # the plant files (config/plants links to the workspace's ros2_ws/config/plants)
        ('share/' + package_name + '/config/plants', sorted(glob('config/plants/*.yaml'))),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='apcs developers',
    maintainer_email='apcs-dev@example.org',
    description=(
        'Dynamics of a satellite with flexible appendages and an antenna pointing '
        'mechanism: the plant integrator, owner of simulation time (/clock) and truth.'
    ),
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'apcs-linear = apcs_dynamics.commands:linear',
            'apcs-plant-response = apcs_dynamics.commands:plant_response',
            'apcs-dynamics = apcs_dynamics.commands:dynamics',
        ],
        # the node's pure core for each console script (apcs-launch --engine inprocess)
        'apcs.cores': [
            'apcs-dynamics = apcs_dynamics.core:DynamicsCore',
        ],
    },
)
