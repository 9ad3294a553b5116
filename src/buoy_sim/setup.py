"""Install buoy_sim: Dynamics plant of the winged mobile buoy and emulated serial devices."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'buoy_sim'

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
    description='Dynamics plant of the winged mobile buoy and emulated serial devices.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'sweep = buoy_sim.sweep:main',
            'device_emulators = buoy_sim.device_emulators:main',
            'plant = buoy_sim.plant_node:main',
        ],
    },
)
