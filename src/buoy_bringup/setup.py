"""
Install buoy_bringup: Node graphs, launch files.

Configuration and the buoy command-line tool.
"""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'buoy_bringup'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml', 'README.md']),
        ('share/' + PACKAGE + '/graphs', glob('graphs/*')),
        ('share/' + PACKAGE + '/launch', glob('launch/*.launch.py')),
        ('share/' + PACKAGE + '/config', glob('config/*')),
        ('share/' + PACKAGE + '/scenarios', glob('scenarios/*.yaml')),
        ('share/' + PACKAGE + '/scenarios/missions', glob('scenarios/missions/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Buoy developers',
    maintainer_email='buoy-dev@example.com',
    description='Node graphs, launch files, configuration and the buoy command-line tool.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'replay = buoy_bringup.replay:main',
            'up = buoy_bringup.launcher:main',
            'scenarios = buoy_bringup.scenario_runner:main',
            'chaos = buoy_bringup.chaos_runner:main',
            'frames = buoy_bringup.frames_node:main',
        ],
    },
)
