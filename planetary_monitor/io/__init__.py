"""Data in and out (ROS-free): the wire format, bags, imported recordings, bundled bags."""
