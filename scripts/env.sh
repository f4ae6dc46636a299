# Sourced (not run; from bash) by scripts/test and scripts/main, or by you from any folder: the environment
# that every apcs process runs in (README "Network safety": loopback-only Fast DDS). The
# profile's path is found from this file's own place, not from the current folder.
#
# Fast DDS 2.14 (the version in the Jazzy wheels) reads only FASTRTPS_DEFAULT_PROFILES_FILE;
# FASTDDS_DEFAULT_PROFILES_FILE is the Fast DDS 3.x name and is silently ignored by 2.14.
# Both are set, to the project's own loopback-only profile.
export RMW_IMPLEMENTATION=rmw_fastrtps_cpp
export FASTDDS_DEFAULT_PROFILES_FILE="$(CDPATH= cd -- "$(dirname -- "${BASH_SOURCE[0]}")/.." >/dev/null && pwd)/ros2_ws/config/dds/fastdds_loopback.xml"
export FASTRTPS_DEFAULT_PROFILES_FILE="$FASTDDS_DEFAULT_PROFILES_FILE"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
export MPLBACKEND=Agg
