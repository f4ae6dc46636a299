"""Install script of the apcs_sensors package (ament_python): colcon on ROS 2 Jazzy, or pip.

Where the console scripts go: colcon honours setup.cfg and puts them in
``install/apcs_sensors/lib/apcs_sensors/``, where ``ros2 run`` looks. pip (``pip install -e`` as
scripts/bootstrap does, or ``pip install``) builds a PEP 660 editable wheel or a plain wheel;
both ignore setup.cfg's script directories, so the scripts land on the virtual environment's
PATH (``.venv/bin``). An editable pip install does not install ``data_files`` (the ament
index marker and package.xml); a plain one does.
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
            'apcs-sensors = apcs_sensors.ros.node:main',
        ],
    },
)
