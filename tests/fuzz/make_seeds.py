#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz targets into tests/fuzz/corpus/<target>/ (run once; the
seeds are committed, and libFuzzer campaigns add what they find: tests/fuzz/run.sh --merge).
Each seed is a well-formed input or one of the hardening issue's malformed examples."""
import json, math, os, pathlib, random, struct, subprocess, sys, tempfile

here = pathlib.Path(__file__).resolve().parent
root = here.parent.parent
corpus = here / "corpus"


def put(target, name, data):
    d = corpus / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data if isinstance(data, bytes) else data.encode())


# Scenario JSON, then "--" and --set lines.
for sc in sorted((root / "deploy" / "scenarios").glob("*.json")):
    put("scenario", "shipped_" + sc.stem, sc.read_text())
small = '{"time": {"steps": 5}, "field": {"nx": 12, "ny": 12}, "observer": {"nx": 12, "ny": 12}}'
put("scenario", "small", small)
for i, s in enumerate(["formations.0.spin_rad_per_step=nan", "field.vx_m_s=nan", "sensor.noise_std=inf",
                       "field.nx=100000", "observer.substeps=2147483647", "time.ts_s=1e308",
                       "time.steps=100000000", "model.terms=lap,lap", "formations.0.radius_m=-0.3",
                       "fusion.graph=0-9", "field.diffusivity_m2_s=1e300", "field.kind=puff",
                       "estimator.kind=ensemble", "fusion.mode=consensus\nfusion.graph=ring",
                       # what the every-key test found, and the new truths' keys
                       "observer.safety=1e-300", "field.release.amplitude=1e-300", "field.release.amplitude=0",
                       "field.ambient=1e308", "formations.0.spin_rad_per_step=-1", "field.solver=exact\nfield.diffusivity_m2_s=0",
                       "field.sources.0.rate_per_s=50\nfield.sources.0.t_start_s=2",
                       "field.wind.0.t_s=2\nfield.wind.0.vx_m_s=0.003\nfield.wind.1.t_s=1",
                       "field.wind.0.t_s=1\nfield.wind.0.vy_m_s=-1",
                       # the cost check (refused before anything is allocated)
                       "field.solver=finite_difference\nfield.nx=1024\nfield.ny=1024\nfield.diffusivity_m2_s=0.05",
                       "estimator.kind=ensemble\nestimator.ensemble.nx=300\nestimator.ensemble.ny=300"]):
    put("scenario", "set_%02d" % i, small + "\n--\n" + s + "\n")
# More agents in a formation than its limit (64): refused naming formations[0].offsets.
spiral = ", ".join('{"x_m": %.4f, "y_m": %.4f}' % (0.3 * math.cos(2.399 * i) * (1 + i % 7) / 7,
                                                  0.3 * math.sin(2.399 * i) * (1 + i % 7) / 7) for i in range(65))
put("scenario", "offsets_65", '{"time": {"steps": 5}, "formations": [{"offsets": [' + spiral + ']}]}')
put("scenario", "trailing_comma", '{"time": {"steps": 10,}}')
put("scenario", "duplicate_key", '{"time": {"steps": 10, "steps": 11}}')
put("scenario", "not_object", "[1, 2, 3]")

# Sensor-grid CSV, then "--" and a baseline CSV.
rng = random.Random(7)
sensors = [(i, 0.5 * (i % 3) + 0.1 * (i // 3), 0.4 * (i // 3) + 0.05 * (i % 3)) for i in range(7)]
rows = ["time_s,sensor_id,x_m,y_m,value_ppm"]
for k in range(8):
    for i, x, y in sensors:
        rows.append("%g,%d,%g,%g,%g" % (k * 1.0, i, x, y, 420 + 60 * math.exp(-((x - 0.5) ** 2 + (y - 0.4) ** 2)) + rng.random()))
grid = "\n".join(rows) + "\n"
baseline = "sensor_id,baseline_ppm\n" + "".join("%d,%g\n" % (i, 410 + i) for i, _, _ in sensors)
put("sensor_grid", "window", grid)
put("sensor_grid", "baseline", grid + "--\n" + baseline)
put("sensor_grid", "bom_crlf", ("\ufeff" + grid.replace("\n", "\r\n")).encode("utf-8"))
put("sensor_grid", "decimal_comma", grid.replace("420.", "420,", 1))
put("sensor_grid", "coincident", grid.replace("0.5,0.05", "0,0"))
put("sensor_grid", "huge_value", grid.replace(",4", ",1e200", 1))
put("sensor_grid", "nan_offset", grid.replace("0.4,", "nan,", 1))
put("sensor_grid", "duplicate_baseline", grid + "--\n" + baseline + "0,999\n")
put("sensor_grid", "huge_baseline", grid + "--\n" + baseline.replace("\n1,411\n", "\n1,1e300\n"))
put("sensor_grid", "collinear", "\n".join(r for r in rows if r.startswith("time_s") or r.split(",")[1] in ("0", "1", "2")) + "\n")

# NetCDF truths (ncgen), one truncated, one with an unwritten variable.
cdl = """netcdf t {
dimensions: time = 3 ; y = 5 ; x = 6 ;
variables: double time(time) ; double x(x) ; double y(y) ; float z(time, y, x) ; %s
data: time = 0, 1, 2 ; x = 0, 0.5, 1, 1.5, 2, 2.5 ; y = 0, 0.5, 1, 1.5, 2 ;
 z = %s ;
}
"""
vals = ", ".join("%g" % (400 + (i * 7) % 13) for i in range(3 * 5 * 6))
with tempfile.TemporaryDirectory() as td:
    # The CF cases: packing, valid_range, units (known, converted, unknown), and two files whose
    # meaning is not what their sizes say: z transposed, times that go back.
    cases = [("classic", "1", ""), ("nc4", "3", ""), ("fill", "1", "z:_FillValue = 400.f ;"),
             ("packed", "1", "z:scale_factor = 0.5f ; z:add_offset = 10.f ;"),
             ("valid_range", "1", "z:valid_range = 0.f, 405.f ;"),
             ("units_cm", "1", 'x:units = "cm" ; y:units = "cm" ; time:units = "hours since 2026-01-01" ;'),
             ("units_unknown", "1", 'x:units = "ft" ;')]
    for name, kind, extra in cases:
        src = pathlib.Path(td) / (name + ".cdl")
        src.write_text(cdl % (extra, vals))
        out = pathlib.Path(td) / (name + ".nc")
        subprocess.run(["ncgen", "-k", kind, "-o", str(out), str(src)], check=True)
        data = out.read_bytes()
        put("netcdf", name, data)
        if name == "classic":
            put("netcdf", "classic_truncated", data[: len(data) // 2])
    for name, text in [("transposed", (cdl % ("", vals)).replace("float z(time, y, x)", "float z(time, x, y)")),
                       ("time_back", (cdl % ("", vals)).replace("time = 0, 1, 2 ;", "time = 0, 2, 1 ;"))]:
        src = pathlib.Path(td) / (name + ".cdl")
        src.write_text(text)
        out = pathlib.Path(td) / (name + ".nc")
        subprocess.run(["ncgen", "-k", "1", "-o", str(out), str(src)], check=True)
        put("netcdf", name, out.read_bytes())
    src = pathlib.Path(td) / "unwritten.cdl"
    src.write_text(cdl.split("data:")[0].replace("%s", "") + "data: time = 0, 1, 2 ; x = 0, 0.5, 1, 1.5, 2, 2.5 ; y = 0, 0.5, 1, 1.5, 2 ;\n}\n")
    out = pathlib.Path(td) / "unwritten.nc"
    subprocess.run(["ncgen", "-k", "1", "-o", str(out), str(src)], check=True)
    put("netcdf", "unwritten", out.read_bytes())

# Topic JSON: first byte = topic kind (Measurement, AgentStatus, CenterEstimate, Parameters,
# MapProbe, FieldMap, Waypoint, ConsensusMsg, SensorReading, Pose, MotionGoal, ReplicaDigest,
# ReplicaHistory).
samples = [
    {"agent_id": 1, "formation_id": 0, "step": 3, "stamp_ns": 3000000000, "x_m": 1.2, "y_m": 2.1, "value": 431.5, "noise_std": 20, "valid": True},
    {"agent_id": 2, "step": 4, "x_m": 1, "y_m": 1, "speed_limit_m_s": 0.05, "health": 1},
    {"formation_id": 0, "step": 1, "center_x_m": 1, "center_y_m": 2, "q_now": [1, 2, 3, 4, 5, 6], "lost_agents": [3], "valid": True},
    {"formation_id": 0, "step": 1, "terms": "lap,z_x", "theta": [0.004, 0.01], "cov": [1, 0, 0, 1], "valid": True},
    {"formation_id": 0, "step": 1, "x_m": 1, "y_m": 2, "z_bar": 430, "has_target": True, "target_x_m": 1.5, "target_y_m": 2},
    {"map_id": 0, "step": 2, "nx": 2, "ny": 2, "dx_m": 0.05, "dy_m": 0.05, "units": "ppm", "values": [1, 2, 3, 4], "std_values": []},
    {"agent_id": 0, "step": 9, "x_m": 1.1, "y_m": 2.2, "max_speed_m_s": 0.05},
    {"agent_id": 0, "step": 2, "phase": 1, "iteration": 2, "degree": 3, "live": 4, "omega": [0] * 21, "q": [0] * 6, "mean": [0] * 9},
    {"agent_id": 3, "stamp_ns": 1797518358804742144, "value": 431.5, "noise_std": 0, "valid": True},
    {"agent_id": 3, "stamp_ns": 1797518358804742144, "x_m": 0.65, "y_m": 0.74, "heading_rad": 1.2, "cov_xx": 1e-4, "cov_yy": 1e-4, "valid": True},
    {"agent_id": 3, "step": 12, "x_m": 0.7, "y_m": 0.8, "speed_limit_m_s": 0.05},
    {"agent_id": 1, "step": 5, "first_step": 4, "digests": [18446744073709551615, 7], "words_per_step": 1, "used": [15, 7], "wanted": [4, 2]},
    {"for_agent": 2, "from_agent": 0, "step": 1, "steps": [0, 1], "agents": [0, 1], "x_m": [1, 1.2], "y_m": [1, 1.1],
     "value": [431.5, 0], "noise_std": [20, 20], "valid": [1, 0]},
]
for k, s in enumerate(samples):
    put("topic_json", "kind%d" % k, bytes([k]) + json.dumps(s).encode())
put("topic_json", "overflow", bytes([0]) + b'{"value": 1e999}')
put("topic_json", "float_range", bytes([5]) + b'{"values": [1e300]}')
put("topic_json", "unknown_key", bytes([6]) + b'{"speed": 1}')
# A reading's position std (a robot's pose): negative, beyond any box, not a number.
for name, v in (("pos_std_negative", b"-0.01"), ("pos_std_huge", b"1e300"), ("pos_std_robot", b"0.01")):
    put("topic_json", name, bytes([0]) + b'{"agent_id": 1, "step": 3, "x_m": 1.2, "y_m": 2.1, "value": 431.5, '
        b'"valid": true, "pos_std_m": ' + v + b'}')

# Inbound: raw bytes per kind (zeros: ids 0, empty vectors; random: anything).
for k in range(13):
    put("inbound", "zeros%d" % k, bytes([k]) + bytes(64))
    put("inbound", "random%d" % k, bytes([k]) + bytes(rng.randrange(256) for _ in range(400)))
print("seeds written under", corpus)


# The Foxglove protocol: a text (0) or binary (1) frame after the first byte.
def ws_protocol_seeds():
    text = ['{"op": "subscribe", "subscriptions": [{"id": 1, "channelId": 0}, {"id": 2, "channelId": 17}]}',
            '{"op": "unsubscribe", "subscriptionIds": [1, 2]}', '{"op": "subscribe", "subscriptions": [{"id": 1}]}',
            '{"op": "subscribe", "subscriptions": [{"id": 4294967296, "channelId": 0}]}',
            '{"op": "advertise", "channels": []}', '{"op": "getParameters", "parameterNames": []}',
            '{"op": 1}', "[]", "not json", '{"op": "subscribe", "subscriptions": [' + "[" * 500 + "]" * 500 + "]}"]
    for i, t in enumerate(text):
        put("ws_protocol", "text_%02d" % i, b"\x00" + t.encode())
    put("ws_protocol", "binary_publish", b"\x01\x01\x00\x00\x00\x00hello")
    put("ws_protocol", "binary_empty", b"\x01")


# CDR: the first byte picks the topic (TopicKind order), the rest a message as a recording holds it.
def cdr_seeds():
    le = b"\x00\x01\x00\x00"
    meas = struct.pack("<iiiiqdddd?", 3, 0, 12, 0, 120000000000, 0.8, 1.0, 415.5, 20.0, True)
    put("cdr", "measurement", b"\x00" + le + meas)
    put("cdr", "measurement_big_endian", b"\x00" + b"\x00\x00\x00\x00" + struct.pack(">iiiiqdddd?", 3, 0, 12, 0, 1, 0.8, 1.0, 4.0, 2.0, False))
    fmap = struct.pack("<iiiqIIdddd", 0, 25, 0, 1, 2, 2, 0.0, 0.0, 0.1, 0.1) + struct.pack("<I", 4) + b"ppm\x00"
    fmap += struct.pack("<I4f", 4, 1, 2, 3, 4) + struct.pack("<I4f", 4, 0.1, 0.2, 0.3, 0.4)
    put("cdr", "fieldmap", b"\x05" + le + fmap)
    put("cdr", "fieldmap_lying_count", b"\x05" + le + fmap[:-20] + struct.pack("<I", 0x7fffffff))
    put("cdr", "truncated", b"\x03" + le + b"\x01\x00")


ws_protocol_seeds()
cdr_seeds()
