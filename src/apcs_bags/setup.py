"""Install script of apcs_bags (ament_python): pip or colcon; see README "Layout".

pip puts the console scripts in the environment's bin; colcon, honouring setup.cfg, in
install/apcs_bags/lib/apcs_bags/ where ros2 run looks.
"""

from setuptools import find_packages, setup

package_name = 'apcs_bags'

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
        'Recording, replay and offline analysis of apcs runs (rosbag2 bags through rosbags).'
    ),
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'apcs-record = apcs_bags.commands:record',
            'apcs-pointing = apcs_bags.commands:pointing',
            'apcs-replay = apcs_bags.commands:replay',
            'apcs-bag-salvage = apcs_bags.commands:bag_salvage',
            'apcs-analyze = apcs_bags.commands:analyze',
        ],
    },
)
