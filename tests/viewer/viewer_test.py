#!/usr/bin/env python3
"""The live view and the recordings, end to end (CTest label `viewer`).

Every client here is written against third-party packages only (tests/viewer/client: the npm
packages @foxglove/ws-protocol, @mcap/core, @foxglove/omgidl-serialization, playwright-core with
Debian's Chromium), so what they decode is what Foxglove and other tools would decode.

  viewer_test.py BIN SRC OUT CASE    CASE: live | realtime | recording | play | robust | page | secure

Each case runs its own lockstep default.json mission (inside the network namespace CTest gives
it: tests/dds/netns_run.sh) and writes what it saw into OUT/CASE/ (kept as the test's artefacts).
"""
import csv
import json
import os
import re
import signal
import subprocess
import sys
import threading
import unittest

BIN, SRC, OUT = (os.path.abspath(a) for a in sys.argv[1:4])
CLIENT = os.path.join(SRC, "tests", "viewer", "client")
SCENARIO = os.path.join(SRC, "deploy", "scenarios", "default.json")
STEPS, AGENTS, FORMATIONS = 575, 4, 1  # default.json
MAP_EVERY = 5  # more map frames than the default 25 (115, not 23): a client's count is not luck
# A mission's processes, its watchers and the clients get this long; the mission itself takes 4 s.
TIMEOUT_S = 120


def out_dir(case):
    d = os.path.join(OUT, case)
    subprocess.run(["rm", "-rf", d], check=True)
    os.makedirs(d)
    return d


def node(script, *args, env=None):
    return subprocess.Popen(["node", os.path.join(CLIENT, script), *args], cwd=CLIENT, env=env)


class Launch:
    """coplan-launch in the background; its stderr is kept, and the live view's URL taken from it."""

    def __init__(self, out, *extra):
        self.lines = []
        self.url = None
        self.url_seen = threading.Event()
        cmd = [os.path.join(BIN, "coplan-launch"), "--config", SCENARIO, "--out", out, "--no-figures",
               "--set", f"runtime.map_every={MAP_EVERY}", *extra]
        self.p = subprocess.Popen(cmd, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.p.stderr:
            self.lines.append(line)
            m = re.search(r"serving (ws://[0-9.]+:[0-9]+)", line)
            if m and not self.url:
                self.url = m.group(1)
                self.url_seen.set()
        self.url_seen.set()

    def wait(self):
        rc = self.p.wait(timeout=TIMEOUT_S)
        self.reader.join(timeout=10)
        return rc

    def log(self):
        return "".join(self.lines)


def start_server(*extra):
    """coplan-foxglove alone on any free port: (process, its ws:// URL, its page's http:// URL)."""
    server = subprocess.Popen([os.path.join(BIN, "coplan-foxglove"), "--port", "0", *extra], stderr=subprocess.PIPE,
                              text=True)
    for line in server.stderr:
        m = re.search(r"serving (ws://([0-9.]+:[0-9]+))", line)
        if m:
            return server, m.group(1), f"http://{m.group(2)}/"
    raise AssertionError("coplan-foxglove did not say where it serves")


def read_json(path):
    with open(path) as f:
        return json.load(f)


def netcdf(path):
    import netCDF4  # Debian's python3-netcdf4, as tools/figures.py uses
    return netCDF4.Dataset(path)


def plain_trace():
    """The mission without any watcher (once per process): what every watched run must equal."""
    if not hasattr(plain_trace, "bytes"):
        # Its own directory per test process: the cases run in parallel (ctest -j2), and a shared
        # one let one case's plain run remove and rewrite the trace another was reading (a cut
        # trace, once in Viewer.robust).
        d = out_dir(f"plain-{os.getpid()}")
        launch = Launch(d)
        assert launch.wait() == 0, launch.log()
        with open(os.path.join(d, "trace.csv"), "rb") as f:
            plain_trace.bytes = f.read()
    return plain_trace.bytes


class Viewer(unittest.TestCase):
    def run_watched(self, case, *extra):
        d = out_dir(case)
        launch = Launch(d, *extra)
        return d, launch

    def assert_trace_unchanged(self, d):
        with open(os.path.join(d, "trace.csv"), "rb") as f:
            self.assertEqual(f.read(), plain_trace(), "a watcher changed the mission's trace")

    def test_live(self):
        """A Foxglove client during the mission decodes >= 20 maps, scenes and thetas; the last theta
        is summary.json's, the last map map.nc's last frame."""
        d, launch = self.run_watched("live", "--foxglove", "0")
        self.assertTrue(launch.url_seen.wait(TIMEOUT_S) and launch.url, launch.log())
        client = node("live.cjs", launch.url, os.path.join(d, "live.json"))
        self.assertEqual(launch.wait(), 0, launch.log())
        self.assertEqual(client.wait(timeout=TIMEOUT_S), 0)
        live = read_json(os.path.join(d, "live.json"))["topics"]
        for topic in ("/map", "/scene", "/theta"):
            self.assertGreaterEqual(live[topic]["count"], 20, topic)
        summary = read_json(os.path.join(d, "summary.json"))
        theta = live["/theta"]["last"]
        self.assertEqual(theta["step"], STEPS - 1)
        for term, est in summary["theta"].items():
            # The printed digits: both are the shortest text of the same double.
            self.assertEqual(repr(theta["theta"][term]), repr(est["estimate"]), term)
        grid = live["/map"]["last"]
        nc = netcdf(os.path.join(d, "map.nc"))
        last = nc.variables["z_bar"][-1, :, :].filled(float("nan")).ravel().tolist()
        ny, nx = nc.variables["z_bar"].shape[1:]
        self.assertEqual((grid["column_count"], grid["rows"]), (nx, ny))
        # Float precision: map.nc and the grid both hold float32 of the same double, so equal.
        self.assertEqual(grid["fields"]["mean"], last)
        self.assertTrue(all(s >= 0 for s in grid["fields"]["std"]))
        self.assert_trace_unchanged(d)

    def test_realtime(self):
        """Launched for a real-time mission, the view reads off the measurement -> waypoint path
        (--off-path): the client still gets the map, theta and a scene of every agent, with the
        formation's centre at its agents' mean and no waypoint; the readings, estimates and
        waypoints are not passed through."""
        d, launch = self.run_watched("realtime", "--foxglove", "0", "--mode", "realtime", "--set", "runtime.rate=20",
                                     "--set", "time.steps=200")
        self.assertTrue(launch.url_seen.wait(TIMEOUT_S) and launch.url, launch.log())
        client = node("live.cjs", launch.url, os.path.join(d, "live.json"), "--all")
        self.assertEqual(launch.wait(), 0, launch.log())
        self.assertEqual(client.wait(timeout=TIMEOUT_S), 0)
        live = read_json(os.path.join(d, "live.json"))["topics"]
        self.assertGreaterEqual(live["/scene"]["count"], 20)
        self.assertGreaterEqual(live["/theta"]["count"], 20)
        self.assertGreaterEqual(live["/map"]["count"], 5)  # 200 steps, a map every 5
        for path_topic in ("/coplan/Measurement", "/coplan/CenterEstimate", "/coplan/Waypoint"):
            self.assertEqual(live[path_topic]["count"], 0, path_topic)
        self.assertGreaterEqual(live["/coplan/AgentStatus"]["count"], 20)
        scene = {e["id"]: e for e in live["/scene"]["last"]["entities"]}
        agents = [m["pose"]["position"] for m in scene["agents"]["spheres"]]
        self.assertEqual(len(agents), AGENTS)
        centres = scene["centres"]["cubes"]
        self.assertEqual(len(centres), FORMATIONS)
        for axis in ("x", "y"):  # the agents' mean, as the filter's centre
            mean = sum(a[axis] for a in agents) / len(agents)
            self.assertAlmostEqual(centres[0]["pose"]["position"][axis], mean, places=12)
        self.assertEqual(scene["waypoints"].get("spheres", []), [])

    def record(self, case):
        d = out_dir(case)
        rec = os.path.join(d, "mission.mcap")
        launch = Launch(d, "--record", rec)
        self.assertEqual(launch.wait(), 0, launch.log())
        return d, rec

    def test_recording(self):
        """The MCAP recording read by @mcap/core: each topic's count is what the mission wrote, and
        the decoded Measurements are every agent's reading of every step at map.nc's positions."""
        d, rec = self.record("recording")
        client = node("recording.cjs", rec, os.path.join(d, "recording.json"))
        self.assertEqual(client.wait(timeout=TIMEOUT_S), 0)
        got = read_json(os.path.join(d, "recording.json"))
        counts = {t: c["count"] for t, c in got["channels"].items()}
        maps = -(-STEPS // MAP_EVERY)  # every MAP_EVERY steps and at the end
        wrote = {  # what the processes of default.json write in lockstep
            "/coplan/Measurement": STEPS * AGENTS,
            "/coplan/AgentStatus": STEPS * AGENTS + AGENTS,  # and each agent's last word as it leaves
            "/coplan/Waypoint": STEPS * AGENTS,
            "/coplan/CenterEstimate": STEPS * FORMATIONS,
            "/coplan/Parameters": STEPS * FORMATIONS,
            "/coplan/MapProbe": STEPS * FORMATIONS,
            "/coplan/FieldMap": maps,
            "/map": maps,
            "/map_stats": maps,
            "/theta": STEPS * FORMATIONS,
            # every agent's status, and once per step the fusion, the planner and the mapper
            "/health": STEPS * AGENTS + AGENTS + 3 * STEPS,
        }
        for topic, n in wrote.items():
            self.assertEqual(counts[topic], n, topic)
        for topic in ("ConsensusMsg", "SensorReading", "Pose", "MotionGoal", "ReplicaDigest", "ReplicaHistory"):
            self.assertEqual(counts["/coplan/" + topic], 0, topic)  # declared, not used by this mission
        self.assertEqual(got["channels"]["/coplan/Measurement"]["schemaEncoding"], "omgidl")
        self.assertEqual(got["channels"]["/map"]["schemaName"], "foxglove.Grid")
        # The readings' positions: their mean is trace.csv's formation centre of the step (to the
        # rounding of a mean of four doubles, 1e-12 m), and each is map.nc's agent position where
        # the mapper kept one (AgentStatus keeps one sample: it may have missed some steps).
        nc = netcdf(os.path.join(d, "map.nc"))
        ax, ay = nc.variables["agent_x"][:].filled(float("nan")), nc.variables["agent_y"][:].filled(float("nan"))
        by_step = {}
        for m in got["measurements"]:
            k, a = m["step"], m["agent_id"]
            self.assertNotIn(a, by_step.setdefault(k, {}), (k, a))
            by_step[k][a] = (m["x_m"], m["y_m"])
            self.assertTrue(m["valid"])
            if ax[k, a] == ax[k, a]:
                self.assertEqual((m["x_m"], m["y_m"]), (float(ax[k, a]), float(ay[k, a])), (k, a))
        self.assertEqual(sorted(by_step), list(range(STEPS)))
        with open(os.path.join(d, "trace.csv")) as f:
            for row in csv.DictReader(f):
                p = by_step[int(row["step"])]
                self.assertEqual(sorted(p), list(range(AGENTS)))
                cx, cy = (sum(v[i] for v in p.values()) / AGENTS for i in (0, 1))
                self.assertAlmostEqual(cx, float(row["center_x_m"]), delta=1e-12)
                self.assertAlmostEqual(cy, float(row["center_y_m"]), delta=1e-12)
        self.assertEqual(got["fieldMaps"][-1]["step"], STEPS - 1)  # the mission's last step

    def test_play(self):
        """coplan-topic play of a recording into a fresh lockstep coplan-mapper gives the recorded
        mission's map (and trace) again."""
        d, rec = self.record("play")
        fresh = os.path.join(d, "replayed")
        os.makedirs(fresh)
        # The fresh mapper waits for its planners' MapProbe readers: an echo stands in for them.
        probe = subprocess.Popen([os.path.join(BIN, "coplan-topic"), "echo", "MapProbe", "--timeout", str(TIMEOUT_S)],
                                 stdout=subprocess.DEVNULL)
        mapper = subprocess.Popen([os.path.join(BIN, "coplan-mapper"), "--config", SCENARIO, "--out", fresh,
                                   "--no-figures", "--set", f"runtime.map_every={MAP_EVERY}"])
        # Half the recorded pace: the fresh mapper alone never falls behind its step window.
        play = subprocess.run([os.path.join(BIN, "coplan-topic"), "play", rec, "--rate", "0.5",
                               "--topics", "CenterEstimate,Parameters,AgentStatus", "--wait-readers", "1"],
                              timeout=TIMEOUT_S, capture_output=True, text=True)
        self.assertEqual(play.returncode, 0, play.stderr)
        self.assertEqual(mapper.wait(timeout=TIMEOUT_S), 0)
        probe.send_signal(signal.SIGINT)
        probe.wait(timeout=TIMEOUT_S)
        a = netcdf(os.path.join(d, "map.nc")).variables["z_bar"][:]
        b = netcdf(os.path.join(fresh, "map.nc")).variables["z_bar"][:]
        self.assertEqual(a.shape, b.shape)
        self.assertEqual(abs(a - b).max(), 0.0)  # float32 of the same doubles
        with open(os.path.join(d, "trace.csv"), "rb") as f, open(os.path.join(fresh, "trace.csv"), "rb") as g:
            self.assertEqual(f.read(), g.read())

    def test_robust(self):
        """A client that stops reading and one that sends 10,000 malformed messages: the mission's
        trace is the plain run's, the stalled client is dropped and the malformed ones refused,
        both counted."""
        d = out_dir("robust")
        server, url, _ = start_server("--max-client-buffer", str(1 << 20))
        resume = os.path.join(d, "resume")
        stalled = node("live.cjs", url, os.path.join(d, "stalled.json"), "--stall", resume)
        malformed = node("malformed.cjs", url, "10000", os.path.join(d, "malformed.json"))
        launch = Launch(d, "--watchers", "1")  # the server sees the mission from its first sample
        self.assertEqual(launch.wait(), 0, launch.log())
        open(resume, "w").close()
        server.send_signal(signal.SIGINT)
        rest = server.communicate(timeout=TIMEOUT_S)[1]
        self.assertEqual(server.returncode, 0, rest)
        for c in (stalled, malformed):
            c.wait(timeout=TIMEOUT_S)
        self.assert_trace_unchanged(d)
        m = re.search(r"(\d+) client\(s\) dropped \(not reading\), (\d+) malformed", rest)
        self.assertIsNotNone(m, rest)
        self.assertGreaterEqual(int(m.group(1)), 1, rest)
        self.assertEqual(int(m.group(2)), 10000, rest)
        self.assertIn("dropped client", rest)
        bad = read_json(os.path.join(d, "malformed.json"))
        self.assertEqual(bad["sent"], 10000)
        self.assertGreater(bad["errors"], 0)  # it read its error statuses while it could

    def test_page(self):
        """The page in headless Chromium during a mission: a screenshot, not blank, whose map region
        has at least 10 distinct colours."""
        d = out_dir("page")
        server, _, url = start_server()
        png, info = os.path.join(d, "page.png"), os.path.join(d, "page.json")
        ready = os.path.join(d, "page_ready")
        page = node("page.cjs", url, png, info, "10", env={**os.environ, "PAGE_READY_FILE": ready})
        # The mission starts once the page is loaded, so the page watches it from its first map.
        import time
        deadline = time.monotonic() + TIMEOUT_S
        while not os.path.exists(ready) and page.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)  # polling a file the page's driver writes (no fixed wait)
        # The ensemble: its map has a std to show (the paper's observer has none).
        launch = Launch(d, "--watchers", "1", "--set", "estimator.kind=ensemble")
        self.assertEqual(page.wait(timeout=TIMEOUT_S), 0)
        self.assertEqual(launch.wait(), 0, launch.log())
        server.send_signal(signal.SIGINT)
        server.communicate(timeout=TIMEOUT_S)
        got = read_json(info)
        self.assertEqual(got["errors"], [])
        self.assertGreaterEqual(int(got["counts"]["frames"]), 10)
        import matplotlib.image  # Debian's python3-matplotlib reads the PNG
        img = matplotlib.image.imread(png)
        box = got["box"]
        x0, y0 = int(box["x"]), int(box["y"])
        region = img[y0:y0 + int(box["height"]), x0:x0 + int(box["width"]), :3]
        colours = {tuple(px) for px in (region * 255).round().astype(int).reshape(-1, 3).tolist()}
        self.assertGreaterEqual(len(colours), 10, f"{len(colours)} distinct colours in the map's region")
        whole = {tuple(px) for px in (img[:, :, :3] * 255).round().astype(int).reshape(-1, 3)[::97].tolist()}
        self.assertGreater(len(whole), 1, "a blank screenshot")


    def test_secure(self):
        """Under DDS Security the watchers take their own identities (make-pki.sh): coplan-foxglove
        and the recorder read the whole mission, and coplan-foxglove's identity may write nothing."""
        d = out_dir("secure")
        pki = os.path.join(d, "pki")
        subprocess.run(["rm", "-rf", pki + ".ca"], check=True)
        made = subprocess.run([os.path.join(SRC, "deploy", "security", "make-pki.sh"), "--config", SCENARIO, "--out", pki,
                               "--bin", BIN], capture_output=True, text=True, timeout=TIMEOUT_S)
        self.assertEqual(made.returncode, 0, made.stdout + made.stderr)
        rec = os.path.join(d, "mission.mcap")
        launch = Launch(d, "--security", pki, "--foxglove", "0", "--record", rec)
        self.assertTrue(launch.url_seen.wait(TIMEOUT_S) and launch.url, launch.log())
        client = node("live.cjs", launch.url, os.path.join(d, "live.json"))
        self.assertEqual(launch.wait(), 0, launch.log())
        self.assertEqual(client.wait(timeout=TIMEOUT_S), 0)
        live = read_json(os.path.join(d, "live.json"))["topics"]
        self.assertGreaterEqual(live["/map"]["count"], 20)  # it reads (the positive control)
        self.assertIn(f"coplan/Measurement {STEPS * AGENTS} ", launch.log())  # the recorder got every reading
        wrote = subprocess.run([os.path.join(BIN, "coplan-topic"), "pub", "--security", pki, "--identity", "coplan-foxglove",
                                "Waypoint", '{"agent_id": 0, "step": 3, "x_m": 1, "y_m": 1, "max_speed_m_s": 1}',
                                "--wait-readers", "0"], capture_output=True, text=True, timeout=TIMEOUT_S)
        self.assertNotEqual(wrote.returncode, 0, "coplan-foxglove's identity could write a Waypoint: " + wrote.stderr)


if __name__ == "__main__":
    case = sys.argv[4]
    sys.argv = sys.argv[:1]
    suite = unittest.TestSuite([Viewer(f"test_{case}")])
    result = unittest.TextTestRunner(verbosity=2).run(suite)
    sys.exit(0 if result.wasSuccessful() else 1)
