"""Plant integration (ROS-free): the diagnostics for plant systems that do not speak ROS.

- :mod:`~planetary_monitor.plant.opcua_server`: an OPC UA server of the statuses (asyncua),
  run by the ``opcua_bridge`` node.
"""
