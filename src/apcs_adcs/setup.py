"""Install script of the apcs_adcs package (ament_python): colcon on ROS 2 Jazzy, or pip.

Where the console scripts go: colcon honours setup.cfg and puts them in
``install/apcs_adcs/lib/apcs_adcs/``, where ``ros2 run`` looks. pip (``pip install -e`` as
scripts/bootstrap does, or ``pip install``) builds a PEP 660 editable wheel or a plain wheel;
both ignore setup.cfg's script directories, so the scripts land on the virtual environment's
PATH (``.venv/bin``). An editable pip install does not install ``data_files`` (the ament
index marker and package.xml); a plain one does.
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
        ('share/' + package_name + '/config', ['config/adcs.yaml']),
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
            'apcs-adcs = apcs_adcs.ros.node:main',
            'apcs-adcs-design = apcs_adcs.design:main',
        ],
    },
)
