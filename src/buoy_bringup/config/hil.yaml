# What the `hil` graph sets beyond each package's own parameter files (applied after them):
# the real wing servo and ballast pump on the bench, the sensors simulated.
plant:
  ros__parameters:
    speed: 1.0                  # real actuators move in real time: the only speed allowed
    hil: true                   # fly wing/state and ballast/state; no emulated servo or pump
recorder:
  ros__parameters:
    exclude: ^/clock$
