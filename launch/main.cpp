#include <CLI/CLI.hpp>

#include "launcher.hpp"

namespace {

// The mission's watchers (observers.hpp).
void AddWatcherOptions(CLI::App& app, coplan::LaunchArgs* a) {
  app.add_option("--foxglove", a->foxglove_port,
                 "serve the mission live on this loopback port (coplan-foxglove: Foxglove WebSocket, and a page at /; "
                 "0: any free port, printed)")
      ->check(CLI::Range(0, 65535));
  app.add_option(
         "--watchers", a->watchers,
         "lockstep: the mission also waits for N watchers of yours (coplan-foxglove, coplan-topic record started "
         "alone) to read every topic before its first step, so they miss nothing")
      ->check(CLI::Range(0, 8));
  app.add_option("--record", a->record, "record every mission topic to this MCAP file (coplan-topic record)");
}

// Where the processes run and how they find each other.
void AddNetworkOptions(CLI::App& app, coplan::LaunchArgs* a) {
  app.add_option("--netns", a->netns_file,
                 "multi-host rehearsal: hosts file, one 'ROLE INDEX NETNS ADDRESS' line per process; each runs in that "
                 "network namespace bound to ADDRESS, with the other addresses as discovery peers")
      ->check(CLI::ExistingFile);
  app.add_option("--discovery", a->discovery,
                 "participant discovery: simple (the vendors' own) or server (Fast DDS: two discovery servers on the "
                 "mapper's host, coplan-discovery; Cyclone DDS: the peers only, no multicast)")
      ->check(CLI::IsMember({"simple", "server"}));
  app.add_option("--naming", a->naming,
                 "topic and type names on the wire for every process (transport.naming): coplan, or ros2 (ROS 2's "
                 "conventions: rt/coplan/measurement, coplan_msgs::msg::dds_::Measurement_, keyless)")
      ->check(CLI::IsMember({"coplan", "ros2"}));
  app.add_option("--ros2-namespace", a->ros2_namespace,
                 "with --naming ros2: the mission's topics under this ROS 2 namespace (rt/NS/coplan/...)");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Starts every coplan process of a scenario on this host", "coplan-launch"};
  coplan::LaunchArgs a;
  app.add_option("--config", a.config, "scenario JSON file")->required()->check(CLI::ExistingFile);
  app.add_option("--out", a.out, "output directory (required unless --print-processes)");
  app.add_flag("--print-processes", a.print_processes,
               "print 'ROLE INDEX FORMATION' for every process of the scenario and exit");
  app.add_option("--set", a.overrides, "override a scenario key: dotted.key=value (repeatable)");
  app.add_option("--dds", a.dds, "fast, cyclone, or mixed (agents on Cyclone, the rest on Fast DDS)")
      ->check(CLI::IsMember({"fast", "cyclone", "mixed"}));
  app.add_option("--mode", a.mode, "lockstep or realtime")->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--domain", a.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--security", a.security,
                 "DDS Security for every process: the mission's material (deploy/security/make-pki.sh); fast or "
                 "cyclone, not mixed")
      ->check(CLI::ExistingDirectory);
  app.add_flag("--no-figures", a.no_figures, "do not write DIR/fig_*.png");
  app.add_flag(
      "--recorder", a.recorder,
      "the replicated ensemble (estimator.kind = ensemble, fusion.mode = consensus): start coplan-mapper too, as "
      "a recorder the mission does not need (it writes DIR/; --kill-mapper kills it, the agents go on)");
  app.add_option(
      "--start-shuffle", a.start_shuffle,
      "fault injection: SEED:MAX_S starts the processes in a shuffled order, each after a random delay up to MAX_S s");
  app.add_flag("--latency", a.latency,
               "agents write DIR/latency_agent_<id>.json (measurement -> waypoint, p50/p99/max ms)");
  app.add_option("--kill-agent", a.kill_agents, "fault injection: ID@STEP kills agent ID when it reports STEP");
  app.add_option("--kill-mapper", a.kill_mapper,
                 "fault injection: kills the mapper at this step (consensus mode: the loop goes on; central: the run "
                 "fails, the summary says why; the replicated ensemble: its --recorder, the agents go on)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--kill-planner", a.kill_planners,
                 "fault injection (consensus mode): F@STEP kills formation F's planner at STEP");
  app.add_option("--stop-agent", a.stop_agents,
                 "fault injection: ID@STEP:SECONDS stops agent ID (SIGSTOP) when it reports STEP, continues it "
                 "(SIGCONT) SECONDS later");
  app.add_option("--restart-agent", a.restart_agents, "fault injection: ID@STEP restarts agent ID (rejoin) at STEP");
  app.add_option("--truth", a.truth,
                 "shared: simulate a finite-difference pde truth once, in a temporary file every agent and the mapper "
                 "map read-only (the default; an exact truth, field.solver, each process computes: cheaper than the "
                 "file); each: every process simulates it")
      ->check(CLI::IsMember({"shared", "each"}));
  app.add_option(
      "--robots", a.robots,
      "run agents on robots (realtime): sim (one coplan-robot-sim each), sim-ros2 (the same on ROS 2's Odometry, "
      "Twist and GasSensor topics), k30-pty (the same, its readings a K30 on a "
      "pty), "
      "external (a robot stack of yours on coplan/SensorReading, Pose, MotionGoal); :IDS for only those agents");
  app.add_option("--k30-fault", a.k30_faults,
                 "fault injection with --robots k30-pty: ID:crc@STEP, ID:silent@STEP:SECONDS or ID:close@STEP:SECONDS "
                 "on agent ID's sensor");
  AddNetworkOptions(app, &a);
  AddWatcherOptions(app, &a);
  return coplan::RunMain(app, argc, argv, [&] { return coplan::RunLaunch(a); });
}
