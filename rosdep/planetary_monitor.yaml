# rosdep keys that rosdistro's rosdep/python.yaml does not (yet) define, for the
# dependencies planetary_monitor declares in package.xml. Add this file as a rosdep source:
#   echo "yaml file://$PWD/rosdep/planetary_monitor.yaml" \
#     | sudo tee /etc/ros/rosdep/sources.list.d/50-planetary-monitor.list && rosdep update
# Versions: pinned in requirements.txt / constraints.txt (rosdep installs the latest).
python3-dask-pip:
  debian:
    pip:
      packages: ['dask[distributed]']
  ubuntu:
    pip:
      packages: ['dask[distributed]']
python3-pyarrow-pip:
  debian:
    pip:
      packages: [pyarrow]
  ubuntu:
    pip:
      packages: [pyarrow]
python3-asyncua-pip:
  debian:
    pip:
      packages: [asyncua]
  ubuntu:
    pip:
      packages: [asyncua]
python3-mcap-pip:
  debian:
    pip:
      packages: [mcap]
  ubuntu:
    pip:
      packages: [mcap]
python3-mcap-ros2-support-pip:
  debian:
    pip:
      packages: [mcap-ros2-support]
  ubuntu:
    pip:
      packages: [mcap-ros2-support]
python3-ruff-pip:
  debian:
    pip:
      packages: [ruff]
  ubuntu:
    pip:
      packages: [ruff]
