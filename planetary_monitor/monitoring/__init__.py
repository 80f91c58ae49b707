"""Condition monitoring (ROS-free): the pipeline that windows the data and runs the checks,
the offline analysis of bags, reports and figures."""
