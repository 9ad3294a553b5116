# Mission state machine status, published at a steady rate by the mission node.
std_msgs/Header header
uint8 mode                # MODE_* below
uint8 phase               # PHASE_* below
string mission_name
uint32 segment_index      # 0-based index of the running mission segment
uint32 segment_count
uint32 cycle              # profiles (Argo) or yos (Glider) completed in this segment
float64 depth             # m, positive down, latest measured
float64 target_depth      # m, positive down, where the current phase is going
float64 wing_angle_target # rad, alpha_w commanded
float64 ballast_target    # m^3, ballast volume commanded (see BallastCommand)
float64 phase_elapsed     # s, time in the current phase
float64 mission_elapsed   # s, time since the mission started
string abort_reason       # empty unless phase is PHASE_ABORT
string abort_cause        # machine-readable cause (e.g. over_depth, leak), empty unless aborted
float64 phase_timeout     # s, when the current phase times out (0 = no timeout)
uint8 MODE_NONE = 0
uint8 MODE_ARGO = 1
uint8 MODE_GLIDER = 2
uint8 PHASE_IDLE = 0
uint8 PHASE_DESCENT = 1
uint8 PHASE_PARK = 2
uint8 PHASE_PROFILE_DESCENT = 3
uint8 PHASE_ASCENT = 4
uint8 PHASE_SURFACE = 5
uint8 PHASE_INFLECT = 6
uint8 PHASE_COMPLETE = 7
uint8 PHASE_ABORT = 8
uint8 PHASE_SELF_TEST = 9         # pre-dive: every sensor fresh, actuators answer
uint8 PHASE_MODE_SWITCH = 10      # wings rotating to the next segment's mode
uint8 PHASE_GLIDE_DIVE = 11
uint8 PHASE_GLIDE_CLIMB = 12
uint8 PHASE_RECOVERY = 13         # grounded: rising off the bottom to hold above it
uint8 PHASE_HOLD = 14             # holding a depth for a duration
