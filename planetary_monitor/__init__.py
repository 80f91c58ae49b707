"""planetary_monitor: planetary gearbox condition monitoring.

The package root and every module outside :mod:`planetary_monitor.nodes` are ROS-free:
they hold the science (gear sets, kinematics, linear and nonlinear models, solvers),
the signal processing and the monitoring pipeline, and import without rclpy.
"""

__version__ = '0.1.0'
