"""Install buoy_identify: the dynamics model's parameters identified from a trial's bag."""
from setuptools import find_packages, setup

PACKAGE = 'buoy_identify'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml', 'README.md']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Buoy developers',
    maintainer_email='buoy-dev@example.com',
    description="The dynamics model's parameters identified from a trial's bag (no ROS).",
    license='Apache-2.0',
    entry_points={'console_scripts': [
        'identify = buoy_identify.cli:main',
        'validate = buoy_identify.validation:main',
    ]},
)
