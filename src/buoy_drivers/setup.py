"""
Install buoy_drivers: Serial drivers of the buoy: depth, IMU, hull sensor.

Wing servo and ballast pump.
"""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'buoy_drivers'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml', 'README.md']),
        ('share/' + PACKAGE + '/config', glob('config/*')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Buoy developers',
    maintainer_email='buoy-dev@example.com',
    description=('Serial drivers of the buoy: depth, IMU, hull sensor, wing servo '
                 'and ballast pump.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'depth_driver = buoy_drivers.depth_driver:main',
            'imu_driver = buoy_drivers.imu_driver:main',
            'hull_driver = buoy_drivers.hull_driver:main',
            'wing_driver = buoy_drivers.wing_driver:main',
            'ballast_driver = buoy_drivers.ballast_driver:main',
        ]
    },
)
