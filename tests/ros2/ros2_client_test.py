#!/usr/bin/env python3
"""A live mission under ROS 2 naming, read and steered by a client written from ROS 2's
conventions only (tests/ros2/ros2_client.c; CTest label `ros2`).

  ros2_client_test.py BIN CLIENT SRC OUT VENDOR    VENDOR: fast | cyclone | mixed

Runs default.json in real time (rate 10, 80 steps) with `--naming ros2` on VENDOR, inside the
network namespace CTest gives it (tests/dds/netns_run.sh), and the client beside it: the client
must read agent 0's readings on rt/coplan/measurement, the planner's waypoints on
rt/coplan/waypoint, find the writers announcing ROS 2's type hash, hold the agent where it tells it (its own waypoints, which the agent must
follow), then read the map as ROS 2 map tools do (OccupancyGrid and GridMap, latched;
output.ros2_map_every = 10). The mission must end as usual (exit 0, a summary)."""
import json
import os
import subprocess
import sys

BIN, CLIENT, SRC, OUT = (os.path.abspath(a) for a in sys.argv[1:5])
VENDOR = sys.argv[5]
# The type hash ROS 2 gives coplan_msgs/msg/Measurement (tools/ros2_msgs.py, checked against ROS 2's
# own hashes by Ros2.TypeHashIsRos2s): what the mission's writers must announce.
sys.path.insert(0, os.path.join(SRC, "tools"))
import ros2_msgs  # noqa: E402
with open(os.path.join(ros2_msgs.MSG_DIR, "Measurement.msg")) as f:
    HASH = ros2_msgs.type_hash("Measurement", f.read(), "Measurement.msg")
SCENARIO = os.path.join(SRC, "deploy", "scenarios", "default.json")
DOMAIN = 7  # the namespace is the test's own: any domain will do
AGENT = 0
# The mission runs 8 s (80 steps at rate 10) after its start-up; each process gets this long.
TIMEOUT_S = 120


def main():
    out = os.path.join(OUT, VENDOR)
    os.makedirs(out, exist_ok=True)
    env = dict(os.environ, COPLAN_UNAUTHENTICATED_OK="1")
    mission = subprocess.Popen(
        [os.path.join(BIN, "coplan-launch"), "--config", SCENARIO, "--out", out, "--mode", "realtime",
         "--dds", VENDOR, "--domain", str(DOMAIN), "--naming", "ros2", "--no-figures",
         "--set", "runtime.rate=10", "--set", "time.steps=80", "--set", "output.ros2_map_every=10"],
        stdout=subprocess.DEVNULL, stderr=open(os.path.join(out, "launch.log"), "w"), env=env)
    try:
        client = subprocess.run([CLIENT, str(DOMAIN), str(AGENT), HASH], stderr=subprocess.PIPE, text=True,
                                timeout=TIMEOUT_S)
        sys.stderr.write(client.stderr)
        rc = mission.wait(timeout=TIMEOUT_S)
    finally:
        if mission.poll() is None:
            mission.kill()
            mission.wait()
    with open(os.path.join(out, "launch.log")) as f:
        log = f.read()
    if client.returncode != 0:
        sys.exit(f"ros2_client_test: the client failed ({client.returncode}); the mission's log:\n{log[-3000:]}")
    if rc != 0:
        sys.exit(f"ros2_client_test: the mission exited {rc}:\n{log[-3000:]}")
    with open(os.path.join(out, "summary.json")) as f:
        s = json.load(f)
    if s["steps"] != 80:
        sys.exit(f"ros2_client_test: the summary has {s['steps']} steps, not 80")
    print(f"ros2_client_test: {VENDOR}: the client read the mission and the agent obeyed it")


if __name__ == "__main__":
    main()
