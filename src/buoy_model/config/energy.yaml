# The power model of the buoy (buoy_model.energy): what it draws, by device. Flown by the
# campaign engine (buoy_campaign) and integrated over a bag by the demo's summary (buoy_log).
# SI units (W, Wh). Each figure says where it comes from: a datasheet, or a typical value
# for the class of part when the vehicle's own part is not chosen yet. A user file (e.g.
# RunSpec.energy_params_file) names only the keys to change. Meaning: buoy_model README.
pump:
  # Hydraulic power to push water out against the sea (p_gauge * flow), over this
  # efficiency. Typical value: small DC gear pumps convert 20 to 40 % of their electrical
  # power into hydraulic power at a few bar.
  efficiency: 0.3
  # Electrical power of the running pump at no head (motor friction, driver electronics),
  # whichever way the water goes: intake is driven by the sea pressure but the motor and
  # valve still run. Typical value: a 12 V pump drawing 0.5 A.
  running_power: 6.0
servo:
  # XM430-W350 while it moves the wing. Typical value between its datasheet figures at
  # 12 V of 40 mA standby and 2.3 A stall: 0.25 A for the light hydrodynamic load.
  moving_power: 3.0
  # XM430-W350 holding with torque on: the datasheet's 40 mA standby current at 12 V.
  holding_power: 0.48
hotel:
  # Always on: the vehicle computer (typical value for a single-board computer, 3 W), the
  # VN-100 (datasheet: about 0.22 W at 5 V), the Keller transmitter and the hull board
  # (typical value together, 0.3 W).
  power: 3.5
battery:
  # Usable energy. Typical value: a 4S2P pack of 18650 Li-ion cells (14.4 V, 6.8 Ah).
  capacity: 98.0
