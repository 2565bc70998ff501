#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <unistd.h>

#include <gtest/gtest.h>

#include "coplan/mission_config.hpp"
#include "coplan/sensor_grid_csv.hpp"

namespace coplan {
namespace {

std::string Scenario(const std::string& body) { return "{" + body + "}"; }

void ExpectConfigError(const std::string& json, const std::string& needle) {
  try {
    config::Scenario s = ParseScenarioJson(json, "test.json");
    ValidateScenario(s);
    FAIL() << "accepted: " << json;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Scenario, DefaultsAreValidAndDocumented) {
  const config::Scenario s = ParseScenarioJson("{}", "empty");
  ValidateScenario(s);
  const LoopOptions o = ToLoopOptions(s);
  EXPECT_EQ(o.steps, 575);
  EXPECT_EQ(o.formations.size(), 1u);
  EXPECT_EQ(o.formations[0].offsets.size(), 4u);
  EXPECT_DOUBLE_EQ(o.observer.grid.dx, 3.5 / 70);
}

// fusion.mode = consensus means the consensus shares with the paper pipeline, and a replica of
// the whole estimator in every agent with the ensemble (never both).
TEST(Scenario, ConsensusWithTheEnsembleIsTheReplicatedEnsemble) {
  auto layout = [](const std::string& json) {
    const config::Scenario s = ParseScenarioJson(json, "t");
    ValidateScenario(s);
    return ToLoopOptions(s);
  };
  const LoopOptions rep = layout(R"({"estimator": {"kind": "ensemble"}, "fusion": {"mode": "consensus"}})");
  EXPECT_TRUE(rep.replicated);
  EXPECT_FALSE(rep.consensus);
  const LoopOptions shares = layout(R"({"fusion": {"mode": "consensus"}})");
  EXPECT_TRUE(shares.consensus);
  EXPECT_FALSE(shares.replicated);
  const LoopOptions central = layout(R"({"estimator": {"kind": "ensemble"}})");
  EXPECT_FALSE(central.consensus || central.replicated);
}

// Every number with a (range) in the schema: a value just outside it is refused naming the key
// and the range, and (a closed bound) the bound itself is accepted. Walks the schema, so a range
// added to scenario.proto is tested without a new line here.
TEST(Scenario, EveryRangedKeyRefusesAValueJustOutsideItsRange) {
  namespace pb = google::protobuf;
  int ranged = 0;
  // Visits every ranged double field below message type d, with the path of keys to it.
  std::function<void(const pb::Descriptor*, std::vector<const pb::FieldDescriptor*>)> walk =
      [&](const pb::Descriptor* d, std::vector<const pb::FieldDescriptor*> path) {
        for (int i = 0; i < d->field_count(); ++i) {
          const pb::FieldDescriptor* f = d->field(i);
          auto at = path;
          at.push_back(f);
          if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
            if (!f->is_repeated()) walk(f->message_type(), at);
            continue;
          }
          if (!f->options().HasExtension(config::range)) continue;
          const bool integer = f->cpp_type() == pb::FieldDescriptor::CPPTYPE_INT32;
          ASSERT_TRUE(integer || f->cpp_type() == pb::FieldDescriptor::CPPTYPE_DOUBLE) << f->full_name();
          ++ranged;
          const std::string spec = f->options().GetExtension(config::range);
          std::string key;
          for (const auto* p : at) key += (key.empty() ? "" : ".") + p->name();
          if (f->is_repeated()) key += "[0]";
          // The bound to step over: "> 0" / ">= 0" the lower; an interval its upper (its lower
          // is 0 or above here, checked by the lower-bound case below when closed).
          const bool lower = spec[0] == '>';
          const bool open = lower ? spec.rfind(">=", 0) != 0 : spec.back() == ')';
          const double bound =
              lower ? std::stod(spec.substr(spec[1] == '=' ? 2 : 1)) : std::stod(spec.substr(spec.find(',') + 1));
          // Just outside: by one for an integer, by a relative 1e-9 for a double.
          const double step = integer ? 1.0 : 1e-9 * std::max(1.0, std::abs(bound));
          auto with = [&](double v) {
            config::Scenario s = ParseScenarioJson("{}", "t");
            pb::Message* m = &s;
            for (size_t k = 0; k + 1 < at.size(); ++k) m = m->GetReflection()->MutableMessage(m, at[k]);
            if (integer) m->GetReflection()->SetInt32(m, f, static_cast<int32_t>(v));
            else if (f->is_repeated()) m->GetReflection()->AddDouble(m, f, v);
            else m->GetReflection()->SetDouble(m, f, v);
            return s;
          };
          const double outside = open ? bound : (lower ? bound - step : bound + step);
          try {
            ValidateScenario(with(outside));
            ADD_FAILURE() << key << " = " << outside << " accepted (range " << spec << ")";
          } catch (const ConfigError& e) {
            EXPECT_NE(std::string(e.what()).find(key + ": must be"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(spec), std::string::npos) << e.what();
          }
          if (!open && !f->is_repeated()) {
            // The closed bound itself passes the range check (another rule may still refuse it,
            // but not by naming the range).
            try {
              ValidateScenario(with(bound));
            } catch (const ConfigError& e) {
              EXPECT_EQ(std::string(e.what()).find(key + ": must be " + spec), std::string::npos) << e.what();
            }
          }
        }
      };
  walk(config::Scenario::descriptor(), {});
  EXPECT_GE(ranged, 84) << "the schema's ranged keys (84 when integers took ranges)";
}

// Every string key with (choices) refuses a value outside them, naming the key and the choices,
// and its default is one of them.
TEST(Scenario, EveryKeyWithChoicesRefusesAnotherValue) {
  namespace pb = google::protobuf;
  int keys = 0;
  std::function<void(const pb::Descriptor*, std::vector<const pb::FieldDescriptor*>)> walk =
      [&](const pb::Descriptor* d, std::vector<const pb::FieldDescriptor*> path) {
        for (int i = 0; i < d->field_count(); ++i) {
          const pb::FieldDescriptor* f = d->field(i);
          auto at = path;
          at.push_back(f);
          if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
            if (!f->is_repeated()) walk(f->message_type(), at);
            continue;
          }
          if (!f->options().HasExtension(config::choices)) continue;
          ASSERT_EQ(f->cpp_type(), pb::FieldDescriptor::CPPTYPE_STRING) << f->full_name();
          ++keys;
          const std::string spec = f->options().GetExtension(config::choices);
          if (f->has_default_value()) {
            EXPECT_NE(("|" + spec + "|").find("|" + f->default_value_string() + "|"), std::string::npos)
                << f->full_name() << " defaults outside its choices";
          }
          std::string key;
          for (const auto* p : at) key += (key.empty() ? "" : ".") + p->name();
          config::Scenario s = ParseScenarioJson("{}", "t");
          pb::Message* m = &s;
          for (size_t k = 0; k + 1 < at.size(); ++k) m = m->GetReflection()->MutableMessage(m, at[k]);
          m->GetReflection()->SetString(m, f, "nope");
          try {
            CheckSchema(s);
            ADD_FAILURE() << key << " = nope accepted (choices " << spec << ")";
          } catch (const ConfigError& e) {
            std::string known = spec;
            for (size_t p = known.find('|'); p != std::string::npos; p = known.find('|', p)) known.replace(p, 1, ", ");
            EXPECT_NE(std::string(e.what()).find(key + ": unknown value 'nope' (known: " + known + ")"),
                      std::string::npos)
                << e.what();
          }
        }
      };
  walk(config::Scenario::descriptor(), {});
  EXPECT_GE(keys, 10) << "the schema's keys with choices";
}

// One source of defaults: a core's options struct, default-constructed, holds the schema's
// defaults for the keys that set it (a core used without a scenario behaves as a scenario that
// leaves the key out). Compared field by field over what the empty scenario converts to.
TEST(Scenario, CoreOptionDefaultsEqualTheSchemaDefaults) {
  const LoopOptions o = ToLoopOptions(ParseScenarioJson("{}", "t"));
  const CooperativeKfOptions kf;
  EXPECT_EQ(o.kf.q_z, kf.q_z);
  EXPECT_EQ(o.kf.q_grad, kf.q_grad);
  EXPECT_EQ(o.kf.q_grad_rel, kf.q_grad_rel);
  EXPECT_EQ(o.kf.q_hess, kf.q_hess);
  EXPECT_EQ(o.kf.q_hess_rel, kf.q_hess_rel);
  EXPECT_EQ(o.kf.q_zt, kf.q_zt);
  EXPECT_EQ(o.kf.q_zt_rel, kf.q_zt_rel);
  EXPECT_EQ(o.kf.q_gt, kf.q_gt);
  EXPECT_EQ(o.kf.gate_sigma, kf.gate_sigma);
  EXPECT_EQ(o.kf.smoother_lag, kf.smoother_lag);
  EXPECT_EQ(o.kf.init_std_z, kf.init_std_z);
  EXPECT_EQ(o.kf.init_std_grad, kf.init_std_grad);
  EXPECT_EQ(o.kf.init_std_hess, kf.init_std_hess);
  const SensorOptions se;
  EXPECT_EQ(o.sensor.noise_std, se.noise_std);
  EXPECT_EQ(o.sensor.saturation, se.saturation);
  const ObserverOptions ob;
  EXPECT_EQ(o.observer.grid.nx, ob.grid.nx);
  EXPECT_EQ(o.observer.grid.ny, ob.grid.ny);
  EXPECT_EQ(o.observer.safety, ob.safety);
  EXPECT_EQ(o.observer.max_diffusivity, ob.max_diffusivity);
  EXPECT_EQ(o.observer.kernel_radius_m, ob.kernel_radius_m);
  EXPECT_EQ(o.observer.gain, ob.gain);
  const PlannerOptions pl;
  EXPECT_EQ(o.planner.gain_x, pl.gain_x);
  EXPECT_EQ(o.planner.gain_y, pl.gain_y);
  EXPECT_EQ(o.planner.min_step_m, pl.min_step_m);
  EXPECT_EQ(o.planner.margin_m, pl.margin_m);
  EXPECT_EQ(o.planner.lawnmower_spacing_m, pl.lawnmower_spacing_m);
  EXPECT_EQ(o.planner.info_reach_m, pl.info_reach_m);
}

TEST(Scenario, ScoreMaskDefaultsToHullForRecordingsOnly) {
  EXPECT_EQ(ScoreMask(ParseScenarioJson("{}", "t")), "all");
  EXPECT_EQ(ScoreMask(ParseScenarioJson(R"({"field": {"kind": "sensor_grid"}})", "t")), "hull");
  EXPECT_EQ(ScoreMask(ParseScenarioJson(R"({"field": {"kind": "sensor_grid"}, "score": {"mask": "all"}})", "t")),
            "all");
}

// The hardening examples (hardening): each non-finite or run-sizing value exits naming its key.
TEST(Scenario, NonFiniteAndOversizedValuesNameTheKey) {
  const std::string sc = std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios/default.json";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"formations.0.spin_rad_per_step=nan", "formations[0].spin_rad_per_step"},
      {"field.vx_m_s=nan", "field.vx_m_s"},
      {"field.ambient=-inf", "field.ambient"},
      {"sensor.noise_std=inf", "sensor.noise_std"},
      {"sensor.saturation=nan", "sensor.saturation"},
      {"fusion.q_z=inf", "fusion.q_z"},
      {"planner.gain_x=inf", "planner.gain_x"},
      {"model.prior_mean=nan", "model.prior_mean[0]"},
      {"field.release.amplitude=inf", "field.release.amplitude"},
      {"domain.lx_m=1e300", "domain.lx_m"},
      {"time.ts_s=1e308", "time.ts_s"},
      {"field.nx=100000", "field.nx"},
      {"observer.substeps=2147483647", "observer.substeps"},
      {"time.steps=100000000", "time.steps"},
      {"model.terms=lap,lap", "model.terms[1]"},
      {"formations.0.radius_m=-0.3", "formations[0].radius_m"},
      {"fusion.graph=0-9", "fusion.graph"},  // central mode has no graph
      // Physical ranges (D and lambda at most 1e3), and a finite-difference truth's explicit
      // sub-steps: 1e5 per step at most (default grid, ts 1 s: D <= ~14 m2/s).
      {"field.diffusivity_m2_s=1e300", "field.diffusivity_m2_s"},
      {"field.solver=finite_difference field.diffusivity_m2_s=100", "sub-steps per step"},
      {"field.decay_1_s=1e9", "field.decay_1_s"},
      {"field.vx_m_s=1e7", "field.vx_m_s"},
  };
  for (const auto& c : cases) {
    try {
      std::istringstream sets(c.first);  // one or more overrides, space-separated
      LoadScenario(sc, {std::istream_iterator<std::string>(sets), std::istream_iterator<std::string>()});
      ADD_FAILURE() << "accepted " << c.first;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.second), std::string::npos) << c.first << ": " << e.what();
    }
  }
}

// Found by fuzz_scenario: with no formations given (the default one), the graph went unchecked.
TEST(Scenario, ConsensusGraphIsCheckedOnTheDefaultFormation) {
  ExpectConfigError(R"({"fusion": {"mode": "consensus", "graph": "rinameng"}})", "fusion.graph");
}

// This round's keys (the field's model error, keep_awake): each names its key and why.
TEST(Scenario, FieldErrorAndKeepAwakeAreCheckedWithTheirKey) {
  const std::string ens = R"("estimator": {"kind": "ensemble", "ensemble": {)";
  ExpectConfigError("{" + ens + R"("field_error_rel": 2}}})",
                    "estimator.ensemble.field_error_rel: must be in [0, 1], got 2");
  ExpectConfigError("{" + ens + R"("field_error_rel": -0.1}}})", "estimator.ensemble.field_error_rel");
  ExpectConfigError("{" + ens + R"("field_error_length_m": 0}}})", "estimator.ensemble.field_error_length_m");
  ExpectConfigError("{" + ens + R"("field_error_modes": 0}}})",
                    "estimator.ensemble: field_error_modes must be in [1, 1024]");
  ExpectConfigError("{" + ens + R"("field_error_modes": 5000}}})", "field_error_modes must be in [1, 1024]");
  // A quoted boolean was read by the protobuf parser ("yes" as true, "no" as false) where --set
  // refuses it; now refused in a file too, naming the key.
  ExpectConfigError(R"({"runtime": {"keep_awake": "yes"}})",
                    "test.json:1:14: runtime.keep_awake: expected true or false, got \"yes\"");
  ExpectConfigError(R"({"output": {"figures": "no"}})", "output.figures: expected true or false");
  ExpectConfigError(R"({"formations": [{"center_x_m": 1}, {"center_x_m": 2, "nonexistent": 1}]})", "nonexistent");
}

// The robot seams: each names its key and why.
TEST(Scenario, RobotSeamsAreCheckedWithTheirKey) {
  ExpectConfigError(R"({"agent": {"pose": "gps"}})",
                    "agent.pose: unknown value 'gps' (known: sim, topic, ros2_odometry)");
  ExpectConfigError(R"({"agent": {"motion": "ros"}})", "agent.motion: unknown value 'ros'");
  ExpectConfigError(R"({"agent": {"sensor": "mqtt"}})",
                    "agent.sensor: unknown value 'mqtt' (known: sim, topic, k30, ros2_gas)");
  ExpectConfigError(R"({"runtime": {"mode": "realtime"}, "agent": {"motion": "topic"}})",
                    "agent.motion: topic needs agent.pose = topic");
  ExpectConfigError(R"({"agent": {"sensor": "topic"}})", "agent.sensor: topic needs runtime.mode = realtime");
  ExpectConfigError(R"({"agent": {"max_age_s": 0}})", "agent.max_age_s");
  ExpectConfigError(R"({"robot": {"pose_rate_hz": 0}})", "robot.pose_rate_hz");
  // The ROS 2 seams: a Twist needs the robot's odometry, real time, ROS 2 names, GasSensor units.
  ExpectConfigError(R"({"runtime": {"mode": "realtime"}, "agent": {"motion": "ros2_twist", "pose": "topic"}})",
                    "agent.motion: ros2_twist needs agent.pose = ros2_odometry");
  ExpectConfigError(R"({"agent": {"pose": "ros2_odometry"}})",
                    "agent.pose: ros2_odometry needs runtime.mode = realtime");
  ExpectConfigError(R"({"runtime": {"mode": "realtime"}, "agent": {"ros2": {"namespace": "lab//robot_{id}"}}})",
                    "agent.ros2.namespace: 'lab//robot_{id}': an empty name");
  ExpectConfigError(R"({"runtime": {"mode": "realtime"}, "agent": {"ros2": {"odom_topic": "odom-1"}}})",
                    "agent.ros2.odom_topic: 'odom-1': '-' is not a letter");
  ExpectConfigError(
      R"({"runtime": {"mode": "realtime"}, "agent": {"sensor": "ros2_gas"}, "output": {"units": "mg/m3"}})",
      "output.units: 'mg/m3' has no olfaction_msgs/GasSensor units constant");
  ExpectConfigError(R"({"agent": {"ros2": {"odom_frame": "map"}}})", "agent.ros2.odom_frame: unknown value 'map'");
  ExpectConfigError(R"({"rls": {"stationary_tolerance_m": -1}})", "rls.stationary_tolerance_m");
}

TEST(Scenario, JsonIsStrict) {
  ExpectConfigError(R"({"time": {"ts_s": 1e555}})",
                    "test.json: not strict JSON: number overflow");  // found by fuzz_scenario
  ExpectConfigError(R"({"time": {"steps": 10,}})", "test.json:1:");
  ExpectConfigError("{\n  \"time\": {\"steps\": 10},\n}", "test.json:3:");
  ExpectConfigError(R"({"time": {"steps": 10, "steps": 20}})", "key 'steps' appears twice");
  ExpectConfigError(R"({"seed": 1, "seed": 2})", "key 'seed' appears twice");
  // The same key in two objects is no duplicate.
  const config::Scenario s = ParseScenarioJson(
      R"({"domain": {"lx_m": 3}, "time": {"ts_s": 1}, "formations": [{"radius_m": 0.3}, {"radius_m": 0.2}]})", "t");
  EXPECT_EQ(s.formations_size(), 2);
}

// One spelling per key, one JSON type per field, the key and its place named: the camelCase alias
// once set a 100 m domain past the duplicate-key check; null, a quoted number and a scalar for a
// list were taken.
// The simulated truth's central advection is stable only with D >= |v| h / 2 (h = 0.025 m on the
// default 141-node grid): below it the run would blow up or ring below ambient with exit 0.
TEST(Scenario, TheTruthsAdvectionNeedsItsDiffusion) {
  const std::string sc = std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios/default.json";
  try {
    LoadScenario(sc, {"field.vx_m_s=0.01", "field.diffusivity_m2_s=0.0001"});
    ADD_FAILURE() << "an unstable truth accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("field.diffusivity_m2_s: the finite-difference truth's advection"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("D >= |v| h / 2 = 0.000125"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(LoadScenario(sc, {"field.vx_m_s=0.01", "field.diffusivity_m2_s=0.000125"}));  // at the bound
}

// Keys with a physical meaning hold physical values (the hardening issue's exit-0 runs): no
// negative release, source rate or decay, a saturation above 0 and above the noise, a simulated
// release or source inside the domain; each refusal names the key.
TEST(Scenario, PhysicalKeysHoldPhysicalValues) {
  const std::string sc = std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios/default.json";
  auto refusal = [&](const std::vector<std::string>& sets) {
    try {
      LoadScenario(sc, sets);
      return std::string();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
  };
  EXPECT_EQ(refusal({"field.release.amplitude=-5"}).rfind("field.release.amplitude: must be in [0, 1e9]", 0), 0u);
  EXPECT_EQ(refusal({"field.source.rate_per_s=-1"}).rfind("field.source.rate_per_s: must be in [0, 1e9]", 0), 0u);
  EXPECT_EQ(refusal({"field.decay_1_s=-0.1"}).rfind("field.decay_1_s: must be in [0, 1000]", 0), 0u);
  EXPECT_EQ(refusal({"sensor.saturation=0"}).rfind("sensor.saturation: must be > 0", 0), 0u);
  EXPECT_EQ(refusal({"sensor.saturation=10"}).rfind("sensor.noise_std: 20.000000 is not below sensor.saturation", 0),
            0u);
  EXPECT_EQ(refusal({"field.release.x_m=100"}).rfind("field.release.x_m: the release at (100, 2.1) m", 0), 0u);
  EXPECT_EQ(refusal({"field.source.rate_per_s=10", "field.source.y_m=-3"}).rfind("field.source.y_m: the source at", 0),
            0u);
  // Nothing released at all: no excess to map, refused; an amount below any sensor too.
  EXPECT_EQ(refusal({"field.release.amplitude=0"}).rfind("field.release.amplitude: is 0 and no source emits", 0), 0u);
  EXPECT_EQ(
      refusal({"field.release.amplitude=1e-300"}).rfind("field.release.amplitude: must be 0 (none) or at least", 0),
      0u);
  EXPECT_EQ(refusal({"field.source.y_m=-3"}), "");  // no source (rate 0): its place is not used
  EXPECT_EQ(refusal({"field.release.amplitude=0", "field.release.x_m=100", "field.source.rate_per_s=10"}),
            "");  // no release: its place is not checked
}

TEST(Scenario, JsonTakesOneSpellingAndOneTypePerKey) {
  ExpectConfigError(R"({"domain": {"lx_m": 3.5, "lxM": 100}})", "test.json:1:26: domain.lxM: spell it lx_m");
  ExpectConfigError(R"({"sensor": {"noiseStd": 5}})", "sensor.noiseStd: spell it noise_std");
  ExpectConfigError(R"({"time": {"tsS": 2}})", "time.tsS: spell it ts_s");
  ExpectConfigError(R"({"seed": null})", "seed: null is not a value");
  ExpectConfigError(R"({"domain": null})", "domain: null is not a value");
  ExpectConfigError(R"({"time": {"steps": "0x10"}})", "time.steps: expected a number, got \"0x10\"");
  ExpectConfigError(R"({"domain": {"lx_m": "3.5"}})", "domain.lx_m: expected a number");
  ExpectConfigError(R"({"model": {"terms": "lap"}})", "model.terms: expected a list [...], got \"lap\"");
  ExpectConfigError(R"({"formations": {}})", "formations: expected a list");
  ExpectConfigError(R"({"model": {"terms": ["lap", 3]}})", "model.terms: item 1: expected a string, got 3");
  ExpectConfigError(R"({"formations": [{"offsets": [{"x_m": "1"}]}]})",
                    "formations[0].offsets[0].x_m: expected a number");
  ExpectConfigError(R"({"field": "pde"})", "field: expected an object");
  // A value quoted in a message is cut at 80 characters.
  try {
    ParseScenarioJson(R"({"name": )" + std::string("[\"") + std::string(100000, 'x') + "\"]}", "t");
    FAIL() << "a list for a string was taken";
  } catch (const ConfigError& e) {
    EXPECT_LT(std::string(e.what()).size(), 200u) << e.what();
  }
}

// Only regular files below a size limit are read: a device, a directory or a huge (sparse) file
// is refused at once naming the file and the limit, before a byte is read.
TEST(Scenario, FilesAreReadOnlyWhenRegularAndBounded) {
  const std::string dir = ::testing::TempDir() + "/coplan_bounded_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const std::string sparse = dir + "/sparse.json";
  { std::ofstream f(sparse); }
  std::filesystem::resize_file(sparse, 2ull << 30);  // 2 GiB of holes: no disk, no memory
  for (const std::string& path : {std::string("/dev/zero"), std::string("/dev/urandom"), dir, sparse}) {
    try {
      LoadScenarioFile(path);
      ADD_FAILURE() << path << " read";
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
      const bool named = what.find("not a regular file") != std::string::npos || what.find("MiB") != std::string::npos;
      EXPECT_TRUE(named) << what;
    }
  }
  config::SensorGrid g;
  g.set_csv("/dev/zero");
  try {
    LoadSensorGrid(g, false);
    ADD_FAILURE() << "/dev/zero read as a recording";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/zero: not a regular file (field.sensor_grid.csv)"), std::string::npos)
        << e.what();
  }
  // A 10 MB cell is quoted in the message up to 80 characters, not echoed whole.
  const std::string wide = dir + "/wide.csv";
  std::ofstream(wide) << "time_s,sensor_id,x_m,y_m,value_ppm\n0,0,0,0," << std::string(10 << 20, '9') << "x\n";
  g.set_csv(wide);
  try {
    LoadSensorGrid(g, false);
    ADD_FAILURE() << "a 10 MB cell read";
  } catch (const ConfigError& e) {
    EXPECT_LT(std::string(e.what()).size(), 300u);
    EXPECT_NE(std::string(e.what()).find("column value_ppm: '99999"), std::string::npos)
        << std::string(e.what()).substr(0, 300);
  }
  g.set_csv(sparse);
  try {
    LoadSensorGrid(g, false);
    ADD_FAILURE() << "a 2 GiB recording read";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the 256 MiB"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Scenario, ShippedScenariosLoad) {
  // Every file in deploy/scenarios (co2_lab and sensor_grid read ../shared data: loaded by their own tests).
  int loaded = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios")) {
    const std::string name = e.path().stem().string();
    if (e.path().extension() != ".json" || name == "co2_lab" || name == "sensor_grid") continue;
    const config::Scenario s = LoadScenario(e.path().string(), {});
    EXPECT_EQ(s.name(), name);
    ++loaded;
  }
  EXPECT_GE(loaded, 5);  // default, advection, two_formations, team16, team16_consensus
}

TEST(Scenario, UnknownKeyWrongTypeAndBadValuesNameTheCulprit) {
  ExpectConfigError(Scenario(R"("planer": {})"), "planer");
  ExpectConfigError(Scenario(R"("time": {"steps": "many"})"), "test.json");
  ExpectConfigError(Scenario(R"("time": {"ts_s": -1})"), "time.ts_s");
  ExpectConfigError(Scenario(R"("sensor": {"noise_std": -3})"), "sensor.noise_std");
  ExpectConfigError(Scenario(R"("planner": {"gain_x": -1})"), "planner.gain_x");
  ExpectConfigError(Scenario(R"("model": {"terms": ["lap", "curl"]})"), "model.terms[1]");
  ExpectConfigError(Scenario(R"("formations": [{"offsets": [{"x_m": 0.1}, {"x_m": -0.1}]}])"), "at least 3");
  ExpectConfigError(
      Scenario(R"("formations": [{"offsets": [{"x_m": 0.3}, {"x_m": -0.3}, {"y_m": 0.3}, {"y_m": -0.3}]}])"),
      "formations[0].offsets");
  ExpectConfigError(Scenario(R"("observer": {"substeps": 1})"), "observer.substeps");
  ExpectConfigError(Scenario(R"("field": {"kind": "lava"})"), "field.kind");
  ExpectConfigError(Scenario(R"("planner": {"dwell": false}, "rls": {"stationary_rows_only": true})"),
                    "rls.stationary_rows_only");
  ExpectConfigError(Scenario(R"("runtime": {"mode": "turbo"})"), "runtime.mode");
  ExpectConfigError(Scenario(R"("rls": {"robust_lag_rows": -1})"), "rls.robust_lag_rows");
}

// The cost check (kMaxNodeUpdatesPerStep, about 2 s a step): the hardening issue's 1024 x 1024
// finite-difference truth with D = 0.05 (1.7e10 updates, 12 s a step) and a 300 x 300 ensemble
// (3.6e9) are refused naming their keys; the defaults, with either truth and the ensemble, pass.
TEST(Scenario, ACostlyTruthOrEnsembleIsRefusedNamingTheKeys) {
  ExpectConfigError(
      Scenario(R"("field": {"solver": "finite_difference", "nx": 1024, "ny": 1024, "diffusivity_m2_s": 0.05})"),
      "field.nx, field.ny: the simulated truth (finite differences) would take");
  ExpectConfigError(Scenario(R"("estimator": {"kind": "ensemble", "ensemble": {"nx": 300, "ny": 300}})"),
                    "estimator.ensemble.members, nx, ny: the ensemble would take up to 3.6e+09 grid-node updates");
  for (const std::string& ok :
       {Scenario(R"("field": {"solver": "finite_difference"})"), Scenario(R"("estimator": {"kind": "ensemble"})")})
    EXPECT_NO_THROW(ValidateScenario(ParseScenarioJson(ok, "ok.json"))) << ok;
}

// The hardening issue's formations of 10,000 offsets (planned 10,003 processes) and 200,000
// (hung): at most kMaxFormationAgents per formation and kMaxMissionAgents in all, refused naming
// the key; 64 in one formation and team64.json's 16 x 4 pass.
TEST(Scenario, FormationsAndMissionsHoldABoundedNumberOfAgents) {
  auto offsets = [](int n) {
    std::string o;
    for (int i = 0; i < n; ++i)  // on a spiral: no three collinear (the filter needs a plane)
      o += std::string(i ? ", " : "") + "{\"x_m\": " + std::to_string(0.3 * std::cos(2.399 * i) * (1 + i % 7) / 7) +
           ", \"y_m\": " + std::to_string(0.3 * std::sin(2.399 * i) * (1 + i % 7) / 7) + "}";
    return "{\"offsets\": [" + o + "]}";
  };
  ExpectConfigError(Scenario(R"("formations": [)" + offsets(65) + "]"),
                    "formations[0].offsets: 65 agents: at most 64 per formation");
  std::string many;
  for (int f = 0; f < 17; ++f) many += std::string(f ? ", " : "") + offsets(64);
  ExpectConfigError(Scenario(R"("formations": [)" + many + "]"), "formations: 1088 agents in all: at most 1024");
  EXPECT_NO_THROW(ValidateScenario(ParseScenarioJson(Scenario(R"("formations": [)" + offsets(64) + "]"), "ok.json")));
  EXPECT_NO_THROW(LoadScenario(std::string(COPLAN_SOURCE_DIR) + "/deploy/scenarios/team64.json", {}));
}

TEST(Scenario, EstimatorKeysAreValidatedAndNameTheCulprit) {
  ExpectConfigError(Scenario(R"("estimator": {"kind": "oracle"})"), "estimator.kind");
  ExpectConfigError(Scenario(R"("planner": {"law": "info"})"), "planner.law");  // info needs the ensemble
  ExpectConfigError(Scenario(R"("planner": {"law": "wander"})"), "planner.law");
  ExpectConfigError(Scenario(R"("score": {"mask": "disc"})"), "score.mask");
  ExpectConfigError(Scenario(R"("score": {"mask": "hull"})"), "score.mask");  // a pde field has no sensors
  ExpectConfigError(Scenario(R"("field": {"sensor_grid": {"holdout": [1]}})"), "field.sensor_grid.holdout");
  const std::string ens = R"("estimator": {"kind": "ensemble", "ensemble": {)";
  ExpectConfigError(Scenario(ens + R"("members": 2}})"), "estimator.ensemble.members");
  ExpectConfigError(Scenario(ens + R"("nx": 3}})"), "estimator.ensemble.nx");
  ExpectConfigError(Scenario(ens + R"("localisation_m": -1}})"), "estimator.ensemble.localisation_m");
  ExpectConfigError(Scenario(ens + R"("rtps_field": 1.5}})"), "estimator.ensemble.rtps_field");
  ExpectConfigError(Scenario(ens + R"("d_log_std": 0}})"), "estimator.ensemble.d_log_std");
  ExpectConfigError(Scenario(ens + R"("blob_amplitude_min": 5000, "blob_amplitude_max": 100}})"),
                    "estimator.ensemble.blob_amplitude_max");
  ExpectConfigError(Scenario(ens + R"("theta_gain": 0.5}})"), "theta_gain");  // measured no better: not a key
  ExpectConfigError(Scenario(ens + R"("max_substeps": 0}})"), "estimator.ensemble.max_substeps");
  ExpectConfigError(Scenario(ens + R"(}}, "model": {"terms": ["lap", "z*lap"]})"), "model.terms");
  // The ensemble with consensus runs replicated in every agent: every agent reads every agent, so no graph.
  ExpectConfigError(Scenario(ens + R"(}}, "fusion": {"mode": "consensus", "graph": "ring"})"), "fusion.graph");
  const std::string src = R"("estimator": {"kind": "source", "source": {)";
  ExpectConfigError(Scenario(src + R"("modes": 2}})"), "estimator.source.modes");
  ExpectConfigError(Scenario(src + R"("d_initial_m2_s": 1}})"), "estimator.source.d_initial_m2_s");
  ExpectConfigError(Scenario(src + R"("sigma_initial_m": 0}})"), "estimator.source.sigma_initial_m");
  ExpectConfigError(Scenario(src + R"("min_readings": 2}})"), "estimator.source.min_readings");
  ExpectConfigError(Scenario(src + R"("starts_per_axis": 0}})"), "estimator.source.starts_per_axis");
  ExpectConfigError(Scenario(src + R"("iterations_per_step": 0}})"), "estimator.source.iterations_per_step");
  ExpectConfigError(Scenario(src + R"("misfit_chi2": -1}})"), "estimator.source.misfit_chi2");
  ExpectConfigError(Scenario(src + R"(}}, "model": {"terms": ["z_x"]})"),
                    "model.terms");  // a release spreads: lap needed
  ExpectConfigError(Scenario(src + R"(}}, "model": {"terms": ["lap", "grad2"]})"), "model.terms");
  ExpectConfigError(Scenario(src + R"(}}, "fusion": {"mode": "consensus"})"), "estimator.kind");
  ExpectConfigError(Scenario(src + R"(}}, "planner": {"law": "info"})"), "planner.law");  // info needs the ensemble
}

TEST(Scenario, SourceEstimatorOptionsReachTheLoopAndItMovesEveryStep) {
  config::Scenario s =
      ParseScenarioJson(R"({"estimator": {"kind": "source", "source": {"modes": 32, "misfit_chi2": 3}}})", "t");
  ValidateScenario(s);
  const LoopOptions o = ToLoopOptions(s);
  EXPECT_EQ(o.estimator, EstimatorKind::kSource);
  EXPECT_EQ(o.source.modes, 32);
  EXPECT_EQ(o.source.misfit_chi2, 3.0);
  EXPECT_EQ(o.source.min_readings, 100);
  EXPECT_EQ(o.planner.law, MotionLaw::kAscend);  // auto: info needs the ensemble
  EXPECT_FALSE(o.planner.dwell);                 // no identifier rows to hold still for
}

TEST(Scenario, PlannerLawAutoIsInfoWithTheEnsembleAndAscendWithThePaper) {
  config::Scenario s = ParseScenarioJson("{}", "t");
  EXPECT_EQ(PlannerLaw(s), "ascend");
  EXPECT_EQ(ToLoopOptions(s).planner.law, MotionLaw::kAscend);
  ApplyOverride(&s, "estimator.kind=ensemble");
  ValidateScenario(s);
  EXPECT_EQ(PlannerLaw(s), "info");
  const LoopOptions o = ToLoopOptions(s);
  EXPECT_EQ(o.planner.law, MotionLaw::kInfo);
  EXPECT_EQ(o.estimator, EstimatorKind::kEnsemble);
  EXPECT_EQ(o.ensemble.members, 100);
  EXPECT_EQ(o.ensemble.grid.nx, 36);
  EXPECT_FALSE(o.planner.dwell);  // unset: the ensemble moves every step
  EXPECT_FALSE(o.rls.stationary_rows_only);
  ApplyOverride(&s, "planner.law=ascend");
  ApplyOverride(&s, "planner.dwell=true");
  EXPECT_EQ(ToLoopOptions(s).planner.law, MotionLaw::kAscend);
  EXPECT_TRUE(ToLoopOptions(s).planner.dwell);
  EXPECT_TRUE(ToLoopOptions(s).rls.stationary_rows_only);
  EXPECT_TRUE(ToLoopOptions(ParseScenarioJson("{}", "t")).planner.dwell);  // paper: dwell
}

TEST(Scenario, OverridesSetNestedRepeatedAndListValues) {
  config::Scenario s = ParseScenarioJson("{}", "t");
  ApplyOverride(&s, "time.steps=10");
  ApplyOverride(&s, "formations.0.center_x_m=1.5");
  ApplyOverride(&s, "model.terms=lap,z_x");
  ApplyOverride(&s, "rls.bias_compensation=false");
  EXPECT_EQ(s.time().steps(), 10);
  EXPECT_DOUBLE_EQ(s.formations(0).center_x_m(), 1.5);
  EXPECT_EQ(s.model().terms_size(), 2);
  EXPECT_FALSE(s.rls().bias_compensation());
  EXPECT_THROW(ApplyOverride(&s, "time.stepz=3"), ConfigError);
  EXPECT_THROW(ApplyOverride(&s, "time.steps=abc"), ConfigError);
  EXPECT_THROW(ApplyOverride(&s, "time=3"), ConfigError);
  EXPECT_THROW(ApplyOverride(&s, "noequals"), ConfigError);
  EXPECT_THROW(ApplyOverride(&s, "formations.5.center_x_m=1"), ConfigError);
}

}  // namespace
}  // namespace coplan
