// What a mission looks like in Foxglove: the channels coplan-foxglove serves and a recording
// carries, and the messages they get from the mission's samples. No DDS and no sockets: samples
// in (the plain wire structs), messages out, so the live view and the recorder are one code.
//
// Channels (docs/GUIDE.md "Watching a mission"):
//   /map      foxglove.Grid, JSON: the map and its std (float32 fields "mean", "std"), frame
//             "domain" (origin at the domain corner, x east, y north, metres). Frames of the
//             lowest map_id seen (0: the mapper's; 1 + A: agent A's replica in the replicated
//             ensemble without a mapper).
//   /scene    foxglove.SceneUpdate, JSON: agents, formation centres, waypoints, info targets,
//             once per step: when the first AgentStatus of a later step arrives, the scene
//             as every agent's status of the step before left it.
//   /theta    coplan.Theta, JSON: each formation's theta-hat and its std per step.
//   /health   coplan.Health, JSON: each process's state as its samples come: every agent's
//             status, each formation's filter (its estimate valid, readings refused, agents
//             lost), each planner and the mapper (the step they are at).
//   /map_stats coplan.MapStats, JSON: each map frame's mean, max and mean std (the viewer has no
//             truth: the map's score against it is in summary.json).
//   /coplan/<Type> every mission topic as it travels: CDR, schema idl/coplan.idl (omgidl).
//
// A view that reads only OffPathKinds() (coplan-foxglove --off-path) still shows the map, theta,
// the agents and the info targets; a formation's centre is then its agents' mean position (the
// centre the filter uses), and no waypoints are drawn (they are read only on the path).
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "coplan/messages.hpp"

namespace coplan {

struct ChannelSpec {
  std::string topic, encoding, schema_name, schema_encoding, schema;
};

// One message for a channel: its payload (JSON text or CDR bytes) and log time.
struct ViewMessage {
  int channel = 0;  // index into MissionView::Channels()
  int64_t log_time_ns = 0;
  std::string payload;
};

class MissionView {
 public:
  // Every channel, in a fixed order: the derived ones, then one per wire kind (TopicKind order).
  static const std::vector<ChannelSpec>& Channels();
  static int ChannelOf(const std::string& topic);  // -1 when there is none
  static int PassThroughChannel(wire::TopicKind k);
  // The kinds written off the measurement -> waypoint path (maps, statuses, probes, parameters):
  // the view needs no other, and its readers add no send to the path's writers (readings,
  // estimates, waypoints). A status is written after the reading, while the agent waits.
  static std::vector<wire::TopicKind> OffPathKinds();

  // A mission sample in (the plain struct of kind k at p, stamped log_time_ns on reception); the
  // messages it yields out, its own pass-through first.
  std::vector<ViewMessage> On(wire::TopicKind k, const void* p, int64_t log_time_ns);

 private:
  struct Agent {
    double x = 0, y = 0;
    int formation = 0, health = 0;
    bool has_waypoint = false;
    double wx = 0, wy = 0;
  };
  struct Formation {
    double cx = 0, cy = 0;
    bool has_estimate = false;  // cx, cy from a CenterEstimate; else the agents' mean
    bool has_target = false;
    double tx = 0, ty = 0;
    int planned_step = -1;  // the latest step a Waypoint came for
  };
  void OnMap(const wire::FieldMap& m, int64_t t, std::vector<ViewMessage>* out);
  std::string Scene(int64_t t) const;
  std::map<int, Agent> agents_;
  std::map<int, Formation> formations_;
  int scene_step_ = -1;   // the latest step an AgentStatus came for
  int probed_step_ = -1;  // the latest step a MapProbe came for
  int map_id_ = -1;       // the map shown on /map: the lowest id seen
};

// RFC 4648 base64 (what JSON carries for a "bytes" field of a Foxglove schema).
std::string Base64(const uint8_t* data, size_t n);

}  // namespace coplan
