"""Install buoy_control: the mission state machine, its controllers and the safety supervisor."""

import glob

from setuptools import find_packages, setup

PACKAGE = 'buoy_control'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml', 'README.md']),
        ('share/' + PACKAGE + '/missions', glob.glob('missions/*.yaml')),
        ('share/' + PACKAGE + '/config', glob.glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Buoy developers',
    maintainer_email='buoy-dev@example.com',
    description='Mission state machine of the buoy (Argo and Glider modes) and its controllers.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'mission = buoy_control.mission_node:main',
            'mission_cli = buoy_control.cli:main',
            'safety = buoy_control.safety_node:main',
        ],
    },
)
