"""Launch the planetary_monitor nodes (simulator, sensor, spectral comparison) on a ROS 2 install.

    ros2 launch planetary_monitor monitor.launch.py
    ros2 launch planetary_monitor monitor.launch.py gearset:=dong2021_consistent \
        profile:=ramp:1000:3000:60 namespace:=rig1
    ros2 launch planetary_monitor monitor.launch.py source:=file \
        params_file:=/path/to/my_monitor.yaml

Several gearboxes on one graph: one launch per rig, each in its namespace; status names then
read ``rig1/planetary_monitor: <check>`` and ``hardware_id`` defaults to the namespace::

    ros2 launch planetary_monitor monitor.launch.py namespace:=rig1
    ros2 launch planetary_monitor monitor.launch.py namespace:=rig2 hardware_id:=gearbox_0815

Parameters come from ``params_file`` (default: the installed config/monitor.yaml); the launch
arguments ``gearset`` (every node), ``source`` and ``profile`` (sensor node), ``hardware_id``
(comparison node; '' = the namespace) and ``use_sim_time`` (every node, e.g. while a bag is
replayed with a ``/clock``) override it. ``namespace`` puts the three nodes (and their
relative topics ``gearbox/...``) in a namespace; ``/diagnostics`` stays absolute.
``opcua_endpoint:=opc.tcp://127.0.0.1:4840/...`` adds the ``opcua_bridge`` node (its security
parameters, for a non-loopback endpoint, go in ``params_file``; docs/plant.md).
"""

from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution, PythonExpression
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

from launch import LaunchDescription

PACKAGE = 'planetary_monitor'


def generate_launch_description():
    arguments = [
        DeclareLaunchArgument(
            'gearset',
            default_value='dong2021',
            description='gear set: a bundled name or a path to a YAML file',
        ),
        DeclareLaunchArgument(
            'source',
            default_value='virtual_rig',
            description='sensor source: virtual_rig, file or daq',
        ),
        DeclareLaunchArgument(
            'profile',
            default_value='constant:1500',
            description='virtual rig speed profile, e.g. ramp:1000:3000:60',
        ),
        DeclareLaunchArgument(
            'namespace',
            default_value='',
            description='namespace of the nodes and their gearbox/... topics (one per rig)',
        ),
        DeclareLaunchArgument(
            'hardware_id',
            default_value='',
            description="hardware_id of the published statuses ('' = the namespace)",
        ),
        DeclareLaunchArgument(
            'use_sim_time',
            default_value='false',
            description='follow /clock (e.g. a bag replayed with a clock) instead of wall time',
        ),
        DeclareLaunchArgument(
            'opcua_endpoint',
            default_value='',
            description="OPC UA endpoint of an opcua_bridge node ('' = none), e.g. "
            'opc.tcp://127.0.0.1:4840/planetary_monitor/; security parameters in params_file',
        ),
        DeclareLaunchArgument(
            'params_file',
            default_value=PathJoinSubstitution(
                [FindPackageShare(PACKAGE), 'config', 'monitor.yaml']
            ),
            description='node parameters (ros__parameters YAML)',
        ),
    ]
    params_file = LaunchConfiguration('params_file')
    namespace = LaunchConfiguration('namespace')
    common = {
        'gearset': LaunchConfiguration('gearset'),
        'use_sim_time': LaunchConfiguration('use_sim_time'),
    }
    sensor = dict(
        common, source=LaunchConfiguration('source'), profile=LaunchConfiguration('profile')
    )
    comparison = dict(common, hardware_id=LaunchConfiguration('hardware_id'))

    return LaunchDescription(
        arguments
        + [
            Node(
                package=PACKAGE,
                executable='simulator_node',
                name='simulator_node',
                namespace=namespace,
                parameters=[params_file, common],
                output='screen',
            ),
            Node(
                package=PACKAGE,
                executable='sensor_node',
                name='sensor_node',
                namespace=namespace,
                parameters=[params_file, sensor],
                output='screen',
            ),
            Node(
                package=PACKAGE,
                executable='spectral_comparison_node',
                name='spectral_comparison_node',
                namespace=namespace,
                parameters=[params_file, comparison],
                output='screen',
            ),
            Node(
                package=PACKAGE,
                executable='opcua_bridge',
                name='opcua_bridge',
                namespace=namespace,
                parameters=[
                    params_file,
                    {
                        'endpoint': LaunchConfiguration('opcua_endpoint'),
                        'use_sim_time': LaunchConfiguration('use_sim_time'),
                    },
                ],
                output='screen',
                condition=IfCondition(
                    PythonExpression(["'", LaunchConfiguration('opcua_endpoint'), "' != ''"])
                ),
            ),
        ]
    )
