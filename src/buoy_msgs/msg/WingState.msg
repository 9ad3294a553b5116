# Measured state of the wing servo, published at a steady rate by the wing driver.
std_msgs/Header header
float64 angle          # rad, measured alpha_w
float64 target         # rad, the goal the servo is moving to
float64 velocity       # rad/s, measured angular rate of the wing
bool moving            # true while the servo reports motion toward the goal
bool torque_enabled    # false: the wing is free (after a fault or before activation)
float64 min_angle      # rad, the lowest alpha_w the driver accepts (the servo's range);
                       # min_angle >= max_angle: unknown
float64 max_angle      # rad, the highest alpha_w the driver accepts
uint8 hardware_error   # bit set of HW_ERROR_* below (0 = healthy)
uint8 HW_ERROR_INPUT_VOLTAGE = 1
uint8 HW_ERROR_OVERHEATING = 4
uint8 HW_ERROR_ENCODER = 8
uint8 HW_ERROR_ELECTRICAL_SHOCK = 16
uint8 HW_ERROR_OVERLOAD = 32
