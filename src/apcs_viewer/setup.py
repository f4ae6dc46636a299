"""Install script of apcs_viewer (ament_python): pip or colcon; see README "Layout".

pip puts the console scripts in the environment's bin; colcon, honouring setup.cfg, in
install/apcs_viewer/lib/apcs_viewer/ where ros2 run looks.
"""

from setuptools import find_packages, setup

package_name = 'apcs_viewer'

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
    description='A run watched live in Foxglove: a foxglove-sdk WebSocket server on loopback.',
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'apcs-view = apcs_viewer.commands:view',
        ],
    },
)
