"""Install buoy_runtime: the one node runtime of the buoy's nodes."""
from setuptools import find_packages, setup

PACKAGE = 'buoy_runtime'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml', 'README.md']),
        ('share/' + PACKAGE + '/dds', ['dds/loopback.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Buoy developers',
    maintainer_email='buoy-dev@example.com',
    description="The one node runtime of the buoy's nodes: main loop, parameters, /diagnostics.",
    license='Apache-2.0',
)
