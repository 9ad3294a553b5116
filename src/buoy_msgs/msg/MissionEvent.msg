# A discrete mission event: a phase or mode change, an inflection, an abort.
std_msgs/Header header
uint8 severity            # SEVERITY_* below
uint8 kind                # KIND_* below
uint8 from_phase          # MissionState.PHASE_*
uint8 to_phase            # MissionState.PHASE_*
string message            # human-readable detail
string cause              # machine-readable cause of an abort or safety trigger (e.g. leak)
uint8 SEVERITY_INFO = 0
uint8 SEVERITY_WARN = 1
uint8 SEVERITY_ERROR = 2
uint8 KIND_MISSION_STARTED = 0
uint8 KIND_PHASE_CHANGED = 1
uint8 KIND_MODE_SWITCHED = 2
uint8 KIND_INFLECTION = 3
uint8 KIND_SEGMENT_COMPLETE = 4
uint8 KIND_MISSION_COMPLETE = 5
uint8 KIND_ABORT = 6
uint8 KIND_RESET = 7
uint8 KIND_SAFETY_TRIGGER = 8     # a safety cause began to hold (it latches an abort when armed)
