"""Install script of apcs_adcs (ament_python): pip or colcon; see README "Layout".

pip puts the console scripts in the environment's bin; colcon, honouring setup.cfg, in
install/apcs_adcs/lib/apcs_adcs/ where ros2 run looks.
"""

from setuptools import find_packages, setup

package_name = 'apcs_adcs'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', ['config/adcs.yaml', 'config/mirror_pd.yaml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='apcs developers',
    maintainer_email='apcs-dev@example.org',
    description=(
        'Antenna drive control system: APM motor torques from the RF sensor and the APM '
        'angle sensor.'
    ),
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'apcs-adcs = apcs_adcs.commands:adcs',
            'apcs-adcs-design = apcs_adcs.commands:adcs_design',
            'apcs-mirror-pd = apcs_adcs.commands:mirror_pd',
        ],
        # the node's pure core for each console script (apcs-launch --engine inprocess)
        'apcs.cores': [
            'apcs-adcs = apcs_adcs.core:AdcsCore',
            'apcs-mirror-pd = apcs_adcs.core:MirrorPdCore',
        ],
    },
)
