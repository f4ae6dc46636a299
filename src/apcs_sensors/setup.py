"""Install script of apcs_sensors (ament_python): pip or colcon; see README "Layout".

pip puts the console scripts in the environment's bin; colcon, honouring setup.cfg, in
install/apcs_sensors/lib/apcs_sensors/ where ros2 run looks.
"""

from setuptools import find_packages, setup

package_name = 'apcs_sensors'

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
        'Sensor models: attitude sensor, gyro, RF sensor and APM angle sensor turning '
        'truth into measurements.'
    ),
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'apcs-sensors = apcs_sensors.commands:sensors',
        ],
        # the node's pure core for each console script (apcs-launch --engine inprocess)
        'apcs.cores': [
            'apcs-sensors = apcs_sensors.core:SensorsCore',
        ],
    },
)
