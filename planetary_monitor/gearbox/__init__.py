"""The gear set and its model (ROS-free): gear-set files, kinematics, the lumped-parameter
model, its solvers, steady states, sweeps, modal analysis and the analyses built on them."""
