# Parameters of the mission node and the safety supervisor (buoy_control), keyed by node name.
# Every parameter is listed with its default; ranges and meaning: src/buoy_control/README.md.
# A mission file's limits replace the supervisor's depth and heartbeat defaults while it runs.
mission:
  ros__parameters:
    control_rate: 10.0          # Hz, state machine steps
    state_rate: 2.0             # Hz, mission/state (the supervisor's heartbeat)
    mission_dir: ''             # relative mission files; empty: share/buoy_control/missions
    plant_params: ''            # dynamics overrides for the plans; empty: buoy_model defaults
safety:
  ros__parameters:
    check_rate: 20.0            # Hz, cause checks (also on every depth and hull reading)
    status_rate: 2.0            # Hz, safety/status (also on every change)
    command_period: 0.5         # s, while armed the commands are sent at least this often
    discovery_window: 5.0       # wall s from start-up: a sensor with no publisher yet is not stale
    water_depth: 10.0           # m, until a mission gives its own
    max_depth: 9.0              # m, over-depth limit until a mission gives its own
    heartbeat_timeout: 3.0      # s of mission silence before an abort, until a mission's own
    lightest_volume: -0.0005    # m^3, emergency ballast target (light: negative)
    argo_wing_angle: 1.5707963267948966   # rad, emergency wing angle (Argo: vertical)
