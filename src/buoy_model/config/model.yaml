# Parameters of the dynamics model (buoy_model): a ROS 2 parameters file for any node that
# flies or plans with the model (the plant node, the mission node) and for `sweep --params`.
# SI units, angles in radians. Every key, its range and its meaning are listed in the
# buoy_model README; a user file passed after this one overrides key by key.
/**:
  ros__parameters:
    vehicle:                      # paper, Table 1
      mass: 14.7                  # kg, m_t (rigid mass at neutral trim)
      pitch_inertia: 2.1          # kg m^2, about the geometric centre (y axis)
      span: 1.4                   # m, W, tip to tip
      hull_diameter: 0.35         # m, d
      pendulum_mass: 3.0          # kg, m_w, off-centre (non-uniformly distributed) mass
      pendulum_offset: 0.14       # m, r_w, below the geometric centre
      hull_volume: 0.0            # m^3, displaced volume; 0 = mass / density (neutral at zero ballast)
      sphere_added_mass_coefficient: 0.5   # added mass = coefficient * rho * sphere volume

    wing:                         # not given by the paper: chosen, see README "Wing geometry"
      chord: 0.10                 # m
      hinge: 0.25                 # fraction of chord from the leading edge (hinge on the hull's H axis)
      added_mass_coefficient: 1.0  # x rho pi c^2 b / 4, normal to the chord

    hydrodynamics:
      model: quasi_steady         # quasi_steady | table
      table_file: ""              # CSV of alpha_deg, CL, CD, CM (model: table); relative to its file
      zero_lift_drag: 0.025       # C_D0 of the wing section at Re ~ 2e4
      oswald_efficiency: 0.8      # e in the induced drag (C_L^2 / (pi e AR))
      stall_angle: 0.1745         # rad (10 deg), centre of the attached -> separated blend
      stall_width: 0.1396         # rad (8 deg), width of that blend (soft stall of a thin plate)
      normal_force_90: 0.0        # C_N at 90 deg; 0 = Viterna 1.11 + 0.018 AR
      sphere_drag_factor: 1.3     # appendage allowance on the smooth-sphere C_D(Re)
      lift_factor: 1.0            # x the wing model's C_L, centre of pressure kept (a perturbation, or identified)
      wing_drag_factor: 1.0       # x the wing model's C_D (identified from trials)
      pitch_damping: 5.6e-3       # N m s^2, quadratic rotational damping

    environment:
      water_depth: 10.0           # m, H (the tank); the bottom the buoy rests on
      density: 1025.0             # kg/m^3, used when density_profile is empty
      # density_profile: [0.0, 1020.0, 10.0, 1027.0]  # flat [depth m, density kg/m^3, ...]; unset = constant
      current: 0.0                # m/s, uniform horizontal current along X
      # current_profile: [0.0, 0.1, 10.0, 0.0]  # flat [depth m, current m/s, ...], added to current; unset = none
      gravity: 9.81               # m/s^2
      kinematic_viscosity: 1.05e-6  # m^2/s, sea water near 18 C
      atmospheric_pressure: 101325.0  # Pa
      surface_damping_ratio: 0.3  # heave damping ratio of the floating hull (wave making)
      bottom_stiffness: 25000.0   # N/m, contact spring
      bottom_damping_ratio: 1.0   # of the contact spring-damper
      bottom_friction: 0.5        # Coulomb coefficient on the bottom
      bottom_friction_speed: 0.01  # m/s, regularisation speed of that friction

    actuators:                    # the stand-alone plant's servo and pump (sweep, tests); the node
      wing_max_rate: 1.0          # flies the emulated (or, in HIL, real) devices instead
      wing_min_angle: -1.5707963267948966  # rad
      wing_max_angle: 1.5707963267948966   # rad
      wing_deadband: 0.0035       # rad (0.2 deg), errors below this do not move the servo
      ballast_flow_rate: 5.0e-5   # m^3/s (50 mL/s)
      ballast_min_volume: -6.0e-4  # m^3 (light: climbs)
      ballast_max_volume: 6.0e-4  # m^3 (heavy: dives)

    sensors:
      pressure_port_x: 0.0        # m, body x of the pressure port from the geometric centre
      pressure_port_z: 0.175      # m, body z (down) of the pressure port: bottom of the hull
