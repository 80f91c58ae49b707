"""ament_python build script for planetary_monitor (colcon build / pip)."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'planetary_monitor'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml')),
        ('share/' + PACKAGE + '/config/gearsets', glob('config/gearsets/*.yaml')),
        ('share/' + PACKAGE + '/launch', glob('launch/*.launch.py')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='planetary_monitor developers',
    maintainer_email='planetary-monitor@example.com',
    description='Planetary gearbox condition monitoring with a nonlinear gear model.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'planetary-monitor = planetary_monitor.cli:main',
            'simulator_node = planetary_monitor.nodes.simulator_node:main',
            'sensor_node = planetary_monitor.nodes.sensor_node:main',
            'spectral_comparison_node = planetary_monitor.nodes.spectral_comparison_node:main',
            'monitor = planetary_monitor.nodes.monitor:main',
            'opcua_bridge = planetary_monitor.nodes.opcua_bridge:main',
        ],
    },
)
