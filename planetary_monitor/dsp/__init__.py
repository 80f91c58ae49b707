"""Signal processing (ROS-free): spectra, condition indicators, data quality."""
