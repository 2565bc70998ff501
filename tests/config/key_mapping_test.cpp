// Every scenario key, one by one: where it lands in the mission's options (LoopOptions, what
// ToLoopOptions gives the cores), or which program reads it instead. A row per key of the
// schema (scenario.proto); the test fails for a key without a row, for a row whose key the
// schema does not have, when setting a key does not reach its field, and when a key said to be
// read elsewhere changes any mapped field.
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "coplan/mission_config.hpp"

namespace coplan {
namespace {

namespace pb = google::protobuf;

std::string Num(double v) {
  if (std::isnan(v)) return "nan";
  char b[40];
  std::snprintf(b, sizeof b, "%.12g", v);
  return b;
}
std::string Nums(const std::vector<double>& v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ",") + Num(x);
  return s;
}

// Element i, NaN when there is none (a reader must not throw at the defaults).
double At(const std::vector<double>& v, size_t i) { return i < v.size() ? v[i] : std::nan(""); }

using Read = std::function<std::string(const LoopOptions&)>;
struct Row {
  std::string key;                // the schema path, without repetition indices
  std::vector<std::string> sets;  // --set assignments (preconditions first, the key's own last)
  Read read;                      // its field in LoopOptions; null: not a mission option
  std::string expect;             // read() after the sets; or, when read is null, who reads the key
  size_t own = 1;                 // how many of the last assignments are the key's own
};
Row MapsWith(std::string key, std::vector<std::string> sets, Read read, std::string expect) {
  return {std::move(key), std::move(sets), std::move(read), std::move(expect)};
}
Row ElsewhereWith(std::string key, std::vector<std::string> sets, std::string reader) {
  return {std::move(key), std::move(sets), nullptr, std::move(reader)};
}
// key=value as the one assignment, for the common case.
Row Maps(const std::string& key, const std::string& value, Read read, std::string expect) {
  return MapsWith(key, {key + "=" + value}, std::move(read), std::move(expect));
}
Row Elsewhere(const std::string& key, const std::string& value, std::string reader) {
  return ElsewhereWith(key, {key + "=" + value}, std::move(reader));
}
// All of sets are the key's own (a repeated message set element by element).
Row Own(Row r) {
  r.own = r.sets.size();
  return r;
}
#define F(expr) [](const LoopOptions& o) { return Num(expr); }

std::vector<Row> Rows() {
  const std::string fsrc = "coplan-sim/coplan-mapper truth (MakeFieldSource)";
  const std::string node = "every process (coplan/node.hpp, the launcher)";
  const std::string out = "the run recorder (coplan/run_recorder.hpp, map.nc, figures)";
  const std::string csv = "field.sensor_grid.csv=grid.csv";  // not read by ToLoopOptions
  return {
      Elsewhere("name", "key_test", out),
      Maps("seed", "7", F(o.seed), "7"),
      Maps("domain.lx_m", "30", F(o.planner.lx_m), "30"),
      Maps("domain.ly_m", "25", F(o.planner.ly_m), "25"),
      Maps("time.ts_s", "0.5", F(o.ts_s), "0.5"),
      Maps("time.steps", "17", F(o.steps), "17"),
      Elsewhere("field.kind", "puff", fsrc),
      Maps("field.diffusivity_m2_s", "0.037", F(At(o.theta_truth, 0)), "0.037"),
      MapsWith("field.vx_m_s", {"model.terms=lap,z_x", "field.vx_m_s=0.25"}, F(At(o.theta_truth, 1)), "-0.25"),
      MapsWith("field.vy_m_s", {"model.terms=lap,z_y", "field.vy_m_s=0.125"}, F(At(o.theta_truth, 1)), "-0.125"),
      MapsWith("field.decay_1_s", {"model.terms=lap,z", "field.decay_1_s=0.01"}, F(At(o.theta_truth, 1)), "-0.01"),
      Maps("field.ambient", "410", F(o.observer.ambient), "410"),
      Elsewhere("field.release.amplitude", "900", fsrc),
      Elsewhere("field.release.x_m", "3", fsrc),
      Elsewhere("field.release.y_m", "3.2", fsrc),
      Elsewhere("field.release.sigma_m", "1.5", fsrc),
      Elsewhere("field.source.rate_per_s", "2", fsrc),
      Elsewhere("field.source.x_m", "3", fsrc),
      Elsewhere("field.source.y_m", "3.2", fsrc),
      Elsewhere("field.source.sigma_m", "1.5", fsrc),
      Elsewhere("field.source.t_start_s", "1", fsrc),
      Elsewhere("field.source.t_end_s", "9", fsrc),
      // field.sources[] and field.wind[]: the truth's further sources and v schedule (MakeFieldSource).
      ElsewhereWith("field.sources.rate_per_s", {"field.sources.0.rate_per_s=2"}, fsrc),
      ElsewhereWith("field.sources.x_m", {"field.sources.0.x_m=3"}, fsrc),
      ElsewhereWith("field.sources.y_m", {"field.sources.0.y_m=3.2"}, fsrc),
      ElsewhereWith("field.sources.sigma_m", {"field.sources.0.sigma_m=1.5"}, fsrc),
      ElsewhereWith("field.sources.t_start_s", {"field.sources.0.t_start_s=1"}, fsrc),
      ElsewhereWith("field.sources.t_end_s", {"field.sources.0.t_end_s=9"}, fsrc),
      ElsewhereWith("field.wind.t_s", {"field.wind.0.t_s=10"}, fsrc),
      ElsewhereWith("field.wind.vx_m_s", {"field.wind.0.vx_m_s=0.001"}, fsrc),
      ElsewhereWith("field.wind.vy_m_s", {"field.wind.0.vy_m_s=0.001"}, fsrc),
      Elsewhere("field.nx", "61", fsrc),
      Elsewhere("field.ny", "61", fsrc),
      Elsewhere("field.safety", "0.3", fsrc),
      Elsewhere("field.solver", "finite_difference", fsrc),
      Elsewhere("field.sensor_grid.csv", "grid.csv", fsrc),
      ElsewhereWith("field.sensor_grid.baseline_csv", {csv, "field.sensor_grid.baseline_csv=b.csv"}, fsrc),
      ElsewhereWith("field.sensor_grid.baseline_window_s", {csv, "field.sensor_grid.baseline_window_s=30"}, fsrc),
      ElsewhereWith("field.sensor_grid.offset_x_m", {csv, "field.sensor_grid.offset_x_m=1"}, fsrc),
      ElsewhereWith("field.sensor_grid.offset_y_m", {csv, "field.sensor_grid.offset_y_m=1"}, fsrc),
      ElsewhereWith("field.sensor_grid.t0_s", {csv, "field.sensor_grid.t0_s=5"}, fsrc),
      ElsewhereWith("field.sensor_grid.smoothing", {csv, "field.sensor_grid.smoothing=0.5"}, fsrc),
      ElsewhereWith(
          "field.sensor_grid.holdout",
          {"field.kind=sensor_grid", csv, "field.sensor_grid.baseline_window_s=60", "field.sensor_grid.holdout=3"},
          fsrc),
      Elsewhere("field.netcdf.path", "f.nc", fsrc),
      Elsewhere("field.netcdf.variable", "co2", fsrc),
      Elsewhere("field.netcdf.time_variable", "t", fsrc),
      Elsewhere("field.netcdf.x_variable", "xx", fsrc),
      Elsewhere("field.netcdf.y_variable", "yy", fsrc),
      Maps("field.truth_known", "false", F(At(o.theta_truth, 0)), "nan"),
      Maps("sensor.noise_std", "3.5", F(o.sensor.noise_std), "3.5"),
      Maps("sensor.saturation", "5000", F(o.sensor.saturation), "5000"),
      Maps("agent.speed_m_s", "0.75", F(o.agent_speed_m_s), "0.75"),
      ElsewhereWith("agent.sensor", {"agent.k30.device=/dev/ttyUSB0", "agent.sensor=k30"},
                    "coplan-agent (its sensor: K30Port)"),
      Elsewhere("agent.k30.device", "/dev/ttyUSB0", "coplan-agent (K30Port)"),
      Elsewhere("agent.k30.timeout_s", "2", "coplan-agent (K30Port)"),
      Elsewhere("agent.k30.period_s", "0.5", "coplan-agent (K30Poller, real time)"),
      Elsewhere("agent.k30.baseline_ppm", "400", "coplan-agent (K30Poller, real time)"),
      ElsewhereWith("agent.pose", {"runtime.mode=realtime", "agent.pose=topic"}, "coplan-agent (RobotLink)"),
      ElsewhereWith("agent.motion", {"runtime.mode=realtime", "agent.pose=topic", "agent.motion=topic"},
                    "coplan-agent (RobotLink)"),
      Elsewhere("agent.max_age_s", "0.25", "coplan-agent (RobotLink)"),
      Elsewhere("output.ros2_map_every", "5", "coplan-mapper (the map for ROS 2 tools)"),
      Elsewhere("output.ros2_map_full_scale", "500", "coplan-mapper (ToOccupancyGrid's full scale)"),
      Elsewhere("agent.ros2.namespace", "lab/robot_{id}", "coplan-agent (RobotLink), coplan-robot-sim (Ros2TopicsOf)"),
      Elsewhere("agent.ros2.odom_topic", "odometry/filtered", "coplan-agent (RobotLink), coplan-robot-sim"),
      Elsewhere("agent.ros2.cmd_vel_topic", "diff_drive/cmd_vel", "coplan-agent (RobotLink), coplan-robot-sim"),
      Elsewhere("agent.ros2.gas_topic", "pid/reading", "coplan-agent (RobotLink), coplan-robot-sim"),
      Elsewhere("agent.ros2.odom_frame", "domain", "coplan-agent (RobotLink: the odom frame's origin)"),
      Elsewhere("agent.ros2.odom_yaw_rad", "1.5", "coplan-agent (RobotLink: the odom frame's heading)"),
      Elsewhere("agent.ros2.max_turn_rad_s", "0.5", "coplan-agent (TrackTarget's turn limit)"),
      Elsewhere("agent.ros2.heading_gain_1_s", "1", "coplan-agent (TrackTarget's heading gain)"),
      Elsewhere("robot.pose_rate_hz", "10", "coplan-robot-sim"),
      Elsewhere("robot.sensor_rate_hz", "0.5", "coplan-robot-sim"),
      Elsewhere("robot.pose_noise_m", "0.02", "coplan-robot-sim"),
      Elsewhere("robot.lag_steps", "2", "coplan-robot-sim"),
      Elsewhere("robot.max_speed_m_s", "0.2", "coplan-robot-sim (Unicycle)"),
      Elsewhere("robot.max_accel_m_s2", "0.5", "coplan-robot-sim (Unicycle)"),
      Elsewhere("robot.max_turn_rad_s", "1", "coplan-robot-sim (Unicycle)"),
      Elsewhere("robot.k30_baseline_ppm", "450", "coplan-robot-sim (K30Pty)"),
      MapsWith("formations.center_x_m", {"formations.0.center_x_m=1.5"}, F(o.formations.at(0).start_center.x()), "1.5"),
      MapsWith("formations.center_y_m", {"formations.0.center_y_m=1.25"}, F(o.formations.at(0).start_center.y()),
               "1.25"),
      // Offsets are taken about their centroid: centre + an equilateral triangle (a = 0.2 m) has centroid (0, 0); four
      // agents estimate z and lap z only in such a symmetric pattern.
      Own(MapsWith("formations.offsets.x_m",
                   {"formations.0.offsets.0.x_m=0", "formations.0.offsets.1.x_m=0.2", "formations.0.offsets.2.x_m=-0.1",
                    "formations.0.offsets.2.y_m=0.17320508075688773", "formations.0.offsets.3.x_m=-0.1",
                    "formations.0.offsets.3.y_m=-0.17320508075688773"},
                   F((o.formations.at(0).offsets.size() > 1 ? o.formations.at(0).offsets[1].x() : NAN)), "0.2")),
      Own(MapsWith("formations.offsets.y_m",
                   {"formations.0.offsets.0.x_m=0", "formations.0.offsets.1.x_m=0.2", "formations.0.offsets.2.x_m=-0.1",
                    "formations.0.offsets.2.y_m=0.17320508075688773", "formations.0.offsets.3.x_m=-0.1",
                    "formations.0.offsets.3.y_m=-0.17320508075688773"},
                   F((o.formations.at(0).offsets.size() > 2 ? o.formations.at(0).offsets[2].y() : NAN)),
                   "0.173205080757")),
      MapsWith("formations.radius_m", {"formations.0.radius_m=0.4"},
               F((o.formations.at(0).offsets.size() > 1 ? o.formations.at(0).offsets[1].x() : NAN)), "0.4"),
      MapsWith("formations.spin_rad_per_step", {"formations.0.spin_rad_per_step=0.1"},
               F(o.formations.at(0).spin_rad_per_step), "0.1"),
      Maps(
          "model.terms", "lap,z",
          [](const LoopOptions& o) {
            return Num(static_cast<double>(o.terms.size())) + ":" +
                   Num(o.terms.size() > 1 ? static_cast<int>(o.terms[1]) : -1);
          },
          "2:" + Num(static_cast<int>(Term::kZ))),
      MapsWith(
          "model.prior_mean", {"model.terms=lap,z_x,z_y", "model.prior_mean=0.1,0.2,0.3"},
          [](const LoopOptions& o) { return Nums(o.rls.prior_mean); }, "0.1,0.2,0.3"),
      MapsWith(
          "model.prior_std", {"model.terms=lap,z_x,z_y", "model.prior_std=2,3,4"},
          [](const LoopOptions& o) { return Nums(o.rls.prior_std); }, "2,3,4"),
      Maps("fusion.mode", "consensus", F(o.consensus), "1"),
      Maps("fusion.q_z", "0.37", F(o.kf.q_z), "0.37"),
      Maps("fusion.q_grad", "4.5", F(o.kf.q_grad), "4.5"),
      Maps("fusion.q_grad_rel", "0.03", F(o.kf.q_grad_rel), "0.03"),
      Maps("fusion.q_hess", "45", F(o.kf.q_hess), "45"),
      Maps("fusion.q_hess_rel", "0.04", F(o.kf.q_hess_rel), "0.04"),
      Maps("fusion.q_zt", "0.06", F(o.kf.q_zt), "0.06"),
      Maps("fusion.q_zt_rel", "0.07", F(o.kf.q_zt_rel), "0.07"),
      Maps("fusion.q_gt", "0.6", F(o.kf.q_gt), "0.6"),
      Maps("fusion.gate_sigma", "4", F(o.kf.gate_sigma), "4"),
      Maps("fusion.smoother_lag", "7", F(o.kf.smoother_lag), "7"),
      Maps("fusion.init_std_z", "150", F(o.kf.init_std_z), "150"),
      Maps("fusion.init_std_grad", "1500", F(o.kf.init_std_grad), "1500"),
      Maps("fusion.init_std_hess", "15000", F(o.kf.init_std_hess), "15000"),
      Maps("fusion.shape_q_m", "0.004", F(o.kf.shape_q_m), "0.004"),
      MapsWith(
          "fusion.graph", {"fusion.mode=consensus", "fusion.graph=ring"}, [](const LoopOptions& o) { return o.graph; },
          "ring"),
      MapsWith("fusion.consensus_iterations", {"fusion.mode=consensus", "fusion.consensus_iterations=5"},
               F(o.consensus_iterations), "5"),
      Maps("rls.forgetting", "0.995", F(o.rls.forgetting), "0.995"),
      Maps("rls.bias_compensation", "false", F(o.rls.bias_compensation), "0"),
      Maps("rls.compensation", "0.8", F(o.rls.compensation), "0.8"),
      Maps("rls.weighted", "false", F(o.rls.weighted), "0"),
      Maps("rls.trapezoid", "false", F(o.rls.trapezoid), "0"),
      Maps("rls.warmup_steps", "9", F(o.rls.warmup_steps), "9"),
      Maps("rls.stationary_rows_only", "false", F(o.rls.stationary_rows_only), "0"),
      Maps("rls.robust_lag_rows", "3", F(o.rls.robust_lag_rows), "3"),
      Maps("rls.stationary_tolerance_m", "0.02", F(o.rls.stationary_tolerance_m), "0.02"),
      Maps("observer.nx", "33", F(o.observer.grid.nx), "33"),
      Maps("observer.ny", "34", F(o.observer.grid.ny), "34"),
      Maps("observer.substeps", "200", F(o.observer.substeps), "200"),
      Maps("observer.safety", "0.3", F(o.observer.safety), "0.3"),
      Maps("observer.max_diffusivity", "0.4", F(o.observer.max_diffusivity), "0.4"),
      Maps("observer.kernel_radius_m", "1.5", F(o.observer.kernel_radius_m), "1.5"),
      Maps("observer.gain", "0.7", F(o.observer.gain), "0.7"),
      Maps("observer.injection", "value", F(o.observer.taylor_injection), "0"),
      Maps("planner.law", "descend", F(static_cast<int>(o.planner.law)), Num(static_cast<int>(MotionLaw::kDescend))),
      Maps("planner.gain_x", "0.02", F(o.planner.gain_x), "0.02"),
      Maps("planner.gain_y", "0.03", F(o.planner.gain_y), "0.03"),
      Maps("planner.max_step_m", "0.2", F(o.planner.max_step_m), "0.2"),
      Maps("planner.min_step_m", "0.01", F(o.planner.min_step_m), "0.01"),
      Maps("planner.margin_m", "1.25", F(o.planner.margin_m), "1.25"),
      Maps("planner.lawnmower_spacing_m", "2.5", F(o.planner.lawnmower_spacing_m), "2.5"),
      MapsWith("planner.dwell", {"rls.stationary_rows_only=false", "planner.dwell=false"}, F(o.planner.dwell), "0"),
      Maps("planner.random_walk_turn_rad", "0.3", F(o.planner.random_walk_turn_rad), "0.3"),
      Maps("planner.info_reach_m", "3.5", F(o.planner.info_reach_m), "3.5"),
      Elsewhere("runtime.mode", "realtime", node),
      Elsewhere("runtime.rate", "2", node),
      Elsewhere("runtime.agent_timeout_s", "1.5", node),
      Elsewhere("runtime.step_timeout_s", "20", node),
      Elsewhere("runtime.map_every", "3", "coplan-mapper (FieldMap every M steps)"),
      Elsewhere("runtime.security", "pki", node),
      Elsewhere("runtime.startup_timeout_s", "90", node),
      Elsewhere("runtime.rt_priority", "20", node),
      Elsewhere("runtime.keep_awake", "true", node),
      Elsewhere("output.snapshot_every", "4", out),
      Elsewhere("output.figures", "false", out),
      Elsewhere("output.units", "mg/m3", out),
      Maps("estimator.kind", "ensemble", F(static_cast<int>(o.estimator)),
           Num(static_cast<int>(EstimatorKind::kEnsemble))),
      Maps("estimator.ensemble.members", "48", F(o.ensemble.members), "48"),
      Maps("estimator.ensemble.nx", "30", F(o.ensemble.grid.nx), "30"),
      Maps("estimator.ensemble.ny", "31", F(o.ensemble.grid.ny), "31"),
      Maps("estimator.ensemble.localisation_m", "3.5", F(o.ensemble.localisation_m), "3.5"),
      Maps("estimator.ensemble.rtps_field", "0.6", F(o.ensemble.rtps_field), "0.6"),
      Maps("estimator.ensemble.rtps_theta", "0.4", F(o.ensemble.rtps_theta), "0.4"),
      Maps("estimator.ensemble.release_rate_std", "250", F(o.ensemble.release_rate_std), "250"),
      Maps("estimator.ensemble.release_rate_walk", "12", F(o.ensemble.release_rate_walk), "12"),
      Maps("estimator.ensemble.release_sigma_m", "0.3", F(o.ensemble.release_sigma_m), "0.3"),
      Maps("estimator.ensemble.release_position_walk_m", "0.01", F(o.ensemble.release_position_walk_m), "0.01"),
      Maps("estimator.ensemble.v_walk_m_s", "0.002", F(o.ensemble.v_walk_m_s), "0.002"),
      Maps("estimator.ensemble.field_error_rel", "0.07", F(o.ensemble.field_error_rel), "0.07"),
      Maps("estimator.ensemble.field_error_length_m", "0.9", F(o.ensemble.field_error_length_m), "0.9"),
      Maps("estimator.ensemble.field_error_modes", "24", F(o.ensemble.field_error_modes), "24"),
      Maps("estimator.ensemble.identify", "false", F(o.ensemble.identifier.enabled), "0"),
      Maps("estimator.ensemble.identify_trust_chi2", "3", F(o.ensemble.identifier.trust_chi2), "3"),
      Maps("estimator.ensemble.identify_leak_modes", "32", F(o.ensemble.identifier.leak_modes), "32"),
      Maps("estimator.ensemble.d_median_m2_s", "0.02", F(o.ensemble.d_median_m2_s), "0.02"),
      Maps("estimator.ensemble.d_log_std", "0.8", F(o.ensemble.d_log_std), "0.8"),
      Maps("estimator.ensemble.v_std_m_s", "0.07", F(o.ensemble.v_std_m_s), "0.07"),
      Maps("estimator.ensemble.decay_std_1_s", "0.003", F(o.ensemble.decay_std_1_s), "0.003"),
      Maps("estimator.ensemble.d_log_floor", "0.15", F(o.ensemble.d_log_floor), "0.15"),
      Maps("estimator.ensemble.v_floor_m_s", "0.011", F(o.ensemble.v_floor_m_s), "0.011"),
      Maps("estimator.ensemble.blobs_max", "3", F(o.ensemble.blobs_max), "3"),
      Maps("estimator.ensemble.blob_amplitude_min", "55", F(o.ensemble.blob_amplitude_min), "55"),
      Maps("estimator.ensemble.blob_amplitude_max", "5500", F(o.ensemble.blob_amplitude_max), "5500"),
      Maps("estimator.ensemble.blob_sigma_min_m", "0.6", F(o.ensemble.blob_sigma_min_m), "0.6"),
      Maps("estimator.ensemble.blob_sigma_max_m", "3.3", F(o.ensemble.blob_sigma_max_m), "3.3"),
      Maps("estimator.ensemble.gate_sigma", "3.5", F(o.ensemble.gate_sigma), "3.5"),
      Maps("estimator.ensemble.huber_sigma", "2.5", F(o.ensemble.huber_sigma), "2.5"),
      Maps("estimator.ensemble.nonnegative", "false", F(o.ensemble.nonnegative), "0"),
      Maps("estimator.ensemble.max_substeps", "77", F(o.ensemble.max_substeps), "77"),
      Maps("estimator.source.modes", "9", F(o.source.modes), "9"),
      Maps("estimator.source.d_initial_m2_s", "0.03", F(o.source.d_initial_m2_s), "0.03"),
      Maps("estimator.source.sigma_initial_m", "0.9", F(o.source.sigma_initial_m), "0.9"),
      Maps("estimator.source.min_readings", "21", F(o.source.min_readings), "21"),
      Maps("estimator.source.starts_per_axis", "4", F(o.source.starts_per_axis), "4"),
      Maps("estimator.source.iterations_per_step", "6", F(o.source.iterations_per_step), "6"),
      Maps("estimator.source.misfit_chi2", "2.5", F(o.source.misfit_chi2), "2.5"),
      Maps("estimator.source.nonnegative", "false", F(o.source.nonnegative), "0"),
      Maps("estimator.source.shape", "leak", F(static_cast<int>(o.source.shape)), "1"),
      Maps("estimator.source.max_readings", "5000", F(o.source.max_readings), "5000"),
      ElsewhereWith("score.mask",
                    {"field.kind=sensor_grid", csv, "field.sensor_grid.baseline_window_s=60", "score.mask=all"},
                    "coplan-sim/coplan-mapper scoring (ScoreMask)"),
  };
}
#undef F

// The schema's leaf keys, repeated messages entered by their type (no indices).
void Leaves(const pb::Descriptor* d, const std::string& prefix, std::set<std::string>* out) {
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) Leaves(f->message_type(), prefix + f->name() + ".", out);
    else out->insert(prefix + f->name());
  }
}

LoopOptions With(const std::vector<std::string>& sets) {
  config::Scenario s = ParseScenarioJson("{}", "key_mapping_test");
  for (const auto& a : sets) ApplyOverride(&s, a);
  ValidateScenario(s);
  return ToLoopOptions(s);
}

TEST(KeyMapping, EverySchemaKeyHasExactlyOneRowAndEveryRowAKey) {
  std::set<std::string> keys;
  Leaves(config::Scenario::descriptor(), "", &keys);
  std::map<std::string, int> rows;
  for (const auto& r : Rows()) ++rows[r.key];
  for (const auto& k : keys)
    EXPECT_EQ(rows.count(k) ? rows[k] : 0, 1) << "scenario key " << k << ": one row in key_mapping_test.cpp";
  for (const auto& [k, n] : rows) EXPECT_TRUE(keys.count(k)) << "row " << k << ": the schema has no such key";
  EXPECT_GT(keys.size(), 120u);  // the walk found the schema (136 keys when written)
}

TEST(KeyMapping, EveryMappedKeyReachesItsFieldAndNoOtherKeyDoes) {
  const std::vector<Row> rows = Rows();
  auto mapped = [&](const LoopOptions& o) {
    std::vector<std::string> v;
    for (const auto& r : rows)
      if (r.read) v.push_back(r.key + "=" + r.read(o));
    return v;
  };
  for (const auto& r : rows) {
    SCOPED_TRACE(r.key);
    // The row's base: its preconditions (the assignments before the key's own) on the defaults.
    LoopOptions base, o;
    try {
      base = With(std::vector<std::string>(r.sets.begin(), r.sets.end() - static_cast<std::ptrdiff_t>(r.own)));
      o = With(r.sets);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "the row's assignments are refused: " << e.what();
      continue;
    }
    if (r.read) {
      EXPECT_NE(r.read(base), r.expect) << "the row's value is the default: it shows nothing";
      EXPECT_EQ(r.read(o), r.expect);
    } else {
      EXPECT_EQ(mapped(o), mapped(base)) << "a key read by " << r.expect << " changed the mission's options";
    }
  }
}

}  // namespace
}  // namespace coplan
