"""Install buoy_log: MCAP recording of every topic in rosbag2 format, playback and log analysis."""

from setuptools import find_packages, setup

PACKAGE = 'buoy_log'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml', 'README.md']),
        ('share/' + PACKAGE + '/config', ['config/foxglove_mission_layout.json']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Buoy developers',
    maintainer_email='buoy-dev@example.com',
    description='MCAP recording of every topic in rosbag2 format, playback and log analysis.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'recorder = buoy_log.recorder_node:main',
            'player = buoy_log.player_node:main',
            'bag = buoy_log.bag_cli:main',
            'foxglove_bridge = buoy_log.foxglove_bridge:main',
        ],
    },
)
