"""ROS 2 launch file: start the pumpsph node with a config.

    ros2 launch launch_configs/pumpsph.launch.py config:=launch_configs/node_default.toml \
        pumpsph:=target/release/pumpsph

The node is a plain executable (not an ament package), so it is started with
ExecuteProcess; `--ros2` enables its DDS transport whatever the config says. Controllers
started alongside should set use_sim_time:=true (the node publishes /clock).
"""
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess
from launch.substitutions import LaunchConfiguration


def generate_launch_description():
    config = LaunchConfiguration("config")
    binary = LaunchConfiguration("pumpsph")
    extra = LaunchConfiguration("extra_args")
    return LaunchDescription([
        DeclareLaunchArgument("config", default_value="launch_configs/node_default.toml",
                              description="pumpsph node config (TOML)"),
        DeclareLaunchArgument("pumpsph", default_value="pumpsph",
                              description="path of the pumpsph binary"),
        DeclareLaunchArgument("extra_args", default_value="--quiet",
                              description="one more pumpsph run flag, e.g. --lockstep"),
        ExecuteProcess(cmd=[binary, "run", config, "--ros2", extra], output="screen",
                       sigterm_timeout="10", sigkill_timeout="15"),
    ])
