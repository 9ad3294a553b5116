"""Install buoy_campaign: the headless campaign engine (the mission flown without ROS)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'buoy_campaign'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml', 'README.md']),
        ('share/' + PACKAGE + '/campaigns', glob('campaigns/*.yaml')),
        ('share/' + PACKAGE + '/campaigns/missions', glob('campaigns/missions/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Buoy developers',
    maintainer_email='buoy-dev@example.com',
    description='Headless campaign engine: missions, faults and seas flown without ROS.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'mission_check = buoy_campaign.rehearsal:main',
            'campaign = buoy_campaign.cli:main',
        ],
    },
)
