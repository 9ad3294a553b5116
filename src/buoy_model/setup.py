"""Install buoy_model: the dynamics model of the winged mobile buoy (no ROS)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'buoy_model'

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
    description='Dynamics model of the winged mobile buoy (no ROS).',
    license='Apache-2.0',
)
