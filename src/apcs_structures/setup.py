"""Install script of apcs_structures (ament_python): pip or colcon; see README "Layout".

Pure NumPy/SciPy: no rclpy. pip puts the console scripts in the environment's bin; colcon,
honouring setup.cfg, in install/apcs_structures/lib/apcs_structures/.
"""

from setuptools import find_packages, setup

package_name = 'apcs_structures'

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
        'Flexible structures for apcs: 3-D frame FE model, CalculiX and NASA 42 Flex '
        'import/export, modal coupling coefficients.'
    ),
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'apcs-fe = apcs_structures.commands:fe',
        ],
    },
)
