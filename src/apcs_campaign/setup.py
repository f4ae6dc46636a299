"""Install script of apcs_campaign (ament_python): pip or colcon; see README "Layout"."""

from setuptools import find_packages, setup

package_name = 'apcs_campaign'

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
    description='Campaigns over uncertain structures on the in-process engine (apcs-campaign).',
    license='Apache-2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'apcs-campaign = apcs_campaign.commands:campaign',
        ],
    },
)
