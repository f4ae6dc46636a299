# Default parameters of the adcs node (antenna drive control), ROS 2 parameter-file format:
#   apcs-adcs --ros-args --params-file src/apcs_adcs/config/adcs.yaml
# The design for the representative ETS-VI plant (ros2_ws/config/plants/ets6.yaml); the
# reasoning and the margins are in src/apcs_adcs/README.md ("Design"), recomputed by
# `apcs-adcs-design`. These numbers equal apcs_adcs.params.DEFAULTS (a test keeps them equal)
# and apcs_adcs.design.design_params() for ets6.yaml to 4 digits (another test).
# Per-axis lists are ordered [apm_az, apm_el].
/**:
  ros__parameters:
    # [s] one torque per tick n T (100 Hz): a multiple of the dynamics step (1 ms). The boom
    # resonances (6.2, 7.9 rad/s) are 40 times below the Nyquist frequency pi/T = 314 rad/s.
    period: 0.01
    # [1] K_B row-major [bx_az, bx_el, by_az, by_el]: beam angles x, y per drive angle.
    # Source: ets6.yaml subreflector.drive_ratio (K_B = 0.3502: apm_az turns the beam about
    # body y, apm_el about body x). The controller maps the beam error to drive angles by K_B^-1.
    drive_ratio: [0.0, 0.3501642, 0.3501642, 0.0]
    # [N m/rad] proportional gain on the drive-equivalent beam error K_B^-1 (rf - b command):
    # kp = I (wn^2 + 2 zeta wn p) - k_p with I = I_AS = 0.11256 kg m^2, k_p = 0.01111 N m/rad
    # (ets6.yaml), wn = 1.0 rad/s, zeta = 0.7, p = 0.3 rad/s (closed-loop poles of the drive).
    kp: [0.1487, 0.1487]
    # [N m/(rad s)] integral gain: ki = I wn^2 p (p = 0.3 rad/s, the integral pole).
    ki: [0.03377, 0.03377]
    # [N m s/rad] rate gain on the filtered APM angle difference: kd = I (2 zeta wn + p).
    kd: [0.1914, 0.1914]
    # [1] set-point weight b: the proportional term acts on K_B^-1 (rf - b command), the
    # integral on K_B^-1 (rf - command). b = ki / (kp p) puts the command path's zero on the
    # integral pole p: a command step sees only the (wn, zeta) pair (3 % overshoot).
    setpoint_weight: [0.7568, 0.7568]
    # [rad/s] first-order low-pass of the APM angle difference (rate estimate): 60 rad/s, 30
    # times the loop crossover (1.9 rad/s), so it costs 1.8 deg of phase there.
    rate_filter_frequency: [60.0, 60.0]
    # [rad/s] second-order roll-off on the torque: 7 rad/s with damping 0.6 puts the loop's
    # phase crossover on the apm_az boom resonance (6.2 rad/s), where |L| is then 11 dB
    # below 0 dB (the issue asks >= 6 dB; the paper's worst case adds 3.6 dB).
    rolloff_frequency: [7.0, 7.0]
    # [1] damping ratio of the roll-off (see rolloff_frequency).
    rolloff_damping: [0.6, 0.6]
    # [N m] torque limit of the APM torquer (representative of a small fine-pointing
    # torquer). The 0.05 deg command step needs 0.28 mN m at most and the 1 N m x 0.4 s body
    # torque 0.07 mN m; only a command step above about 9 deg of beam (25 deg of drive, far
    # beyond the APM stroke) or a fault would reach the limit.
    torque_limit: [0.05, 0.05]
    # [s] with non-finite measurements (sensor dropout) the last torque is held this long,
    # then zero torque (coast) until a complete tick arrives: 1 s at 0.3 mN m turns the
    # subreflector by at most 1.3 mrad, well inside the APM stroke.
    max_hold: 1.0
