"""Install script of apcs_reproduce (ament_python): pip or colcon; see README "Layout".

Runs distributed simulations through apcs-launch (subprocesses); imports no rclpy itself.
pip puts the console scripts in the environment's bin; colcon, honouring setup.cfg, in
install/apcs_reproduce/lib/apcs_reproduce/.
"""

from setuptools import find_packages, setup

package_name = 'apcs_reproduce'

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
        'The paper reproduced claim by claim: figures and a report '
        '(apcs-reproduce --out DIR).'
    ),
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'apcs-reproduce = apcs_reproduce.commands:reproduce',
        ],
    },
)
