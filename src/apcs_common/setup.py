"""Install script of apcs_common (ament_python): pip or colcon; see README "Layout".

pip puts the console scripts in the environment's bin; colcon, honouring setup.cfg, in
install/apcs_common/lib/apcs_common/ where ros2 run looks.
"""

from setuptools import find_packages, setup

package_name = 'apcs_common'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['dds/*.xml']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='apcs developers',
    maintainer_email='apcs-dev@example.org',
    description=(
        'Shared pieces of the apcs nodes: the lock-step rule, time and message '
        'conversions, QoS, the loopback-only Fast DDS environment.'
    ),
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'apcs-dds-profile = apcs_common.commands:dds_profile',
        ],
    },
)
