# rosdep keys the packages need that ros/rosdistro's rosdep/*.yaml do not define.
# Register this file once, before `rosdep install`:
#   echo "yaml file://$PWD/rosdep/buoy.yaml" | sudo tee /etc/ros/rosdep/sources.list.d/50-buoy.list
#   rosdep update
# tests/test_package_dependencies.py checks that every pip package named here is pinned in
# requirements/python.txt.
python3-foxglove-sdk-pip:
  debian:
    pip:
      packages: [foxglove-sdk]
  ubuntu:
    pip:
      packages: [foxglove-sdk]
python3-xarray-pip:
  debian:
    pip:
      packages: [xarray]
  ubuntu:
    pip:
      packages: [xarray]
python3-pyarrow-pip:
  debian:
    pip:
      packages: [pyarrow]
  ubuntu:
    pip:
      packages: [pyarrow]
python3-dask-distributed-pip:
  debian:
    pip:
      packages: [dask, distributed]
  ubuntu:
    pip:
      packages: [dask, distributed]
