"""Install script of the apcs_common package (ament_python): colcon on ROS 2 Jazzy, or pip.

Where the console scripts go: colcon honours setup.cfg and puts them in
``install/apcs_common/lib/apcs_common/``, where ``ros2 run`` looks. pip (``pip install -e`` as
scripts/bootstrap does, or ``pip install``) builds a PEP 660 editable wheel or a plain wheel;
both ignore setup.cfg's script directories, so the scripts land on the virtual environment's
PATH (``.venv/bin``). An editable pip install does not install ``data_files`` (the ament
index marker and package.xml); a plain one does.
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
            'apcs-dds-profile = apcs_common.profiles:main',
        ],
    },
)
