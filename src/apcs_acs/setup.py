"""Install script of apcs_acs (ament_python): pip or colcon; see README "Layout".

pip puts the console scripts in the environment's bin; colcon, honouring setup.cfg, in
install/apcs_acs/lib/apcs_acs/ where ros2 run looks.
"""

from setuptools import find_packages, setup

package_name = 'apcs_acs'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', ['config/acs.yaml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='apcs developers',
    maintainer_email='apcs-dev@example.org',
    description=(
        'Attitude control system: commanded body control torque from the attitude and '
        'gyro measurements.'
    ),
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'apcs-acs = apcs_acs.commands:acs',
            'apcs-acs-design = apcs_acs.commands:acs_design',
        ],
        # the node's pure core for each console script (apcs-launch --engine inprocess)
        'apcs.cores': [
            'apcs-acs = apcs_acs.core:AcsCore',
        ],
    },
)
