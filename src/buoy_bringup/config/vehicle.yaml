# What the `vehicle` graph sets beyond each package's own parameter files (applied after them).
recorder:
  ros__parameters:
    max_bag_size: 1073741824    # bytes: a long mission's bag splits into 1 GiB files
