# Default parameters of the acs node (apcs_acs), ROS 2 parameter-file format.
# The design for the representative ETS-VI (ros2_ws/config/plants/ets6.yaml) and its margins:
# src/apcs_acs/README.md "Design"; recompute them with
#   .venv/bin/apcs-acs-design ros2_ws/config/plants/ets6.yaml --paddle-angles 0 30 45 60 90
# Axes are the body axes x (roll), y (pitch), z (yaw). SI units; angles in radians.
# The same numbers are apcs_acs.params.DEFAULTS (a test keeps the two equal).
/**:
  ros__parameters:
    # [s] 10 Hz: the earth sensor / gyro sampling of a GEO coarse-pointing ACS; 80 times the
    # loop's 0.012 Hz crossover, so the sample-and-hold costs about 0.2 deg of phase margin.
    period: 0.1
    # Rigid-body PID per axis: kp = J wn^2, kd = 2 zeta J wn, ki = kp wn / 10 with
    # wn = 0.045 rad/s (0.0072 Hz), zeta = 0.8 and J the whole spacecraft's axis inertia in
    # ets6.yaml when designed (17574.5, 3214.458, 18052.12 kg m^2); the ets6.yaml derived
    # from the FE paddles and reflector has 17600.6, 3211.4, 18078.2 kg m^2 (within 0.15 %),
    # kept without retuning: the margins in the README are those of the current file.
    # Gain crossover 0.075 rad/s (0.012 Hz): coarse pointing of a 2 t spacecraft
    # (0.01-0.03 Hz), a decade and more below the paddle bending modes that the roll and yaw
    # loops see (1.0-1.7 rad/s free-free over the day).
    # [N m/rad]
    kp: [35.58836, 6.509277, 36.55554]
    # [N m s/rad], on the gyro rate
    kd: [1265.364, 231.441, 1299.753]
    # [N m/(rad s)]: integral time 1/(0.1 wn) = 222 s; removes the offset of a constant
    # disturbance torque (solar pressure) for about 3 deg of phase margin. PID on a double
    # integrator is conditionally stable: a lower gain margin of about -22 dB results.
    ki: [0.1601476, 0.02929175, 0.1644999]
    # [N m] per axis: reaction wheel torque of the class flown on 2 t GEO satellites of the era
    # (0.1-0.2 N m). The 1 N m, 0.4 s disturbance of docs/MODEL.md needs less than 0.05 N m.
    torque_limit: [0.2, 0.2, 0.2]
    # [rad/s], [1]: second-order roll-off low-pass w^2 / (s^2 + 2 zeta w s + w^2) (Tustin,
    # prewarped at w) on the PID output. 0.25 rad/s (0.04 Hz) is 3.3 times the crossover and
    # 4 to 7 times below the paddle modes it must attenuate (by 24 to 33 dB), so that every
    # flexible mode stays 12 dB or more below 0 dB in the loop at every solar array drive angle
    # (gain stabilisation: the drive's daily rotation moves the paddle bending modes between
    # roll and yaw and between 1.0 and 1.7 rad/s; the loop gain at a mode grows about 3 dB per
    # -10 % of its frequency: 6.5 dB are left with all paddle frequencies 20 % low).
    # zeta 0.7: flat pass band, about 25 deg of lag at the crossover.
    rolloff_frequency: [0.25, 0.25, 0.25]
    rolloff_damping: [0.7, 0.7, 0.7]
    # [rad/s], [1]: notch (s^2 + 2 zz w s + w^2) / (s^2 + 2 zp w s + w^2) per axis; 0 = none.
    # Not used: the paddle modes move in frequency and between axes during the day, so a notch
    # would have to be wide; the roll-off alone gives the margins.
    notch_frequency: [0.0, 0.0, 0.0]
    notch_zeta_zero: [0.0, 0.0, 0.0]
    notch_zeta_pole: [0.5, 0.5, 0.5]
    # [s]: an axis whose measurements are NaN (sensor dropout) holds its last torque this long,
    # then coasts with zero torque: 5 s is small against the loop's 1/wn = 22 s, and holding
    # 0.2 N m for 5 s puts at most 1 N m s into a wheel.
    max_hold: 5.0
