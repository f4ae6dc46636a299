# Parameters of the mirror_pd node (apparatus 2's mirror drive, paper Fig. 8 / Table 2),
# ROS 2 parameter-file format:
#   apcs-mirror-pd --ros-args -r __ns:=/apcs -p use_sim_time:=true \
#       --params-file src/apcs_adcs/config/mirror_pd.yaml
# The design is in src/apcs_adcs/MIRROR_PD.md; these numbers equal apcs_adcs.mirror.DEFAULTS
# and apcs_adcs.mirror.design_gains() to 4 digits.
/**:
  ros__parameters:
    # [s] one torque per tick n T (100 Hz), a multiple of the dynamics step (1 ms);
    # wn T = 0.063, so the continuous design below holds to a few per cent.
    period: 0.01
    # drive axis: the joint name of plants/apparatus2.yaml's one drive axis
    joint: mirror
    # [1] K_B of plants/apparatus2.yaml (drive_ratio [[1.0], [0.0]]): beam x = drive angle
    drive_ratio: 1.0
    # [N m/rad] kp = I_AS wn^2 - k_p, I_AS = 5.0e-4 kg m^2 (Table 2), k_p = 0
    # (plants/apparatus2.yaml), wn = 2 pi rad/s (1 Hz): 2.7 times the boom mode (2.30 rad/s),
    # so the drive holds the mirror on the boom tip (the boom rings near its locked-mirror
    # frequency w_ASB / sqrt(C) = 2.296 rad/s)
    kp: 0.01974
    # [N m s/rad] kd = 2 zeta wn I_AS, zeta = 0.7 (4.6 % overshoot of the drive pair)
    kd: 0.004398
    # [rad/s] first-order low-pass of the angle difference (rate estimate): about 10 wn,
    # 6 deg of phase at wn
    rate_filter_frequency: 60.0
    # [N m] torque limit, representative of a small dc motor (the paper gives none); the
    # 0.05 deg step needs 1.7e-5 N m, so the loop stays linear
    torque_limit: 0.01
