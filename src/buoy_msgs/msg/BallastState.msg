# Measured state of the ballast pump, published at a steady rate by the ballast driver.
std_msgs/Header header
float64 volume          # m^3, ballast volume relative to neutral trim (see BallastCommand)
float64 target_volume   # m^3, the target the pump is driving to
float64 flow_rate       # m^3/s, positive while taking water in (getting heavier)
bool at_limit           # true when the tank is at its minimum or maximum volume
float64 min_volume      # m^3, the lightest volume the driver accepts (the tank's own limit
                        # within the driver's range); min_volume >= max_volume: unknown
float64 max_volume      # m^3, the heaviest volume the driver accepts
uint8 fault             # one of FAULT_* below
uint8 FAULT_NONE = 0
uint8 FAULT_STALL = 1        # motor commanded but no flow (e.g. jammed at a limit)
uint8 FAULT_OVERCURRENT = 2
uint8 FAULT_SENSOR = 3       # volume sensor out of range
