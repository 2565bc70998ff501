/* A ROS 2-style client of a live coplan mission (--naming ros2), written from ROS 2's conventions
 * only: its types are the DDS IDL that ROS 2 makes of the .msg files of ros2/coplan_msgs (coplan_msgs.idl,
 * modules coplan_msgs::msg::dds_, keyless), compiled by Cyclone DDS's idlc; its topics are
 * rt/coplan/<name>, its data XCDR1, its partitions none (a ROS 2 node's). Nothing of coplan's
 * code is linked in.
 *
 *   coplan_ros2_client DOMAIN AGENT TYPEHASH
 *
 * Checks that the mission's writer of rt/coplan/measurement announces TYPEHASH (RIHS01_..., the
 * hash ROS 2 gives coplan_msgs/msg/Measurement) in its USER_DATA as ROS 2 does ("typehash=...;").
 * Reads agent AGENT's readings on rt/coplan/measurement and the planner's waypoints on
 * rt/coplan/waypoint; then publishes waypoints of its own for that agent on rt/coplan/waypoint
 * (reliable, transient-local: what the mission's readers ask for), holding it at the place of its
 * last reading for kHeld steps, and checks that the agent's readings of the last kChecked of those
 * steps are taken there: the mission obeyed. Then reads the map as ROS 2 map tools do
 * (transient-local): a nav_msgs/OccupancyGrid on rt/coplan/map (values -1..100, width x height
 * cells) and a grid_map_msgs/GridMap on rt/coplan/grid_map (a "mean" layer of as many cells).
 * Exit 0 then; 1 with a sentence on stderr otherwise. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dds/dds.h>

#include "coplan_msgs.h"
#include "ros2_std.h"

enum { kHeld = 12, kChecked = 4, kLead = 3 };
static const double kAt = 1e-9; /* m: the agent is where it was told (MoveToward lands on a reachable target) */
static const dds_duration_t kTimeout = DDS_SECS(60);

static int fail(const char* what) {
  fprintf(stderr, "coplan_ros2_client: %s\n", what);
  return 1;
}

/* Cyclone on loopback only, as every process of the mission (no traffic leaves the host). */
static const char* kConfig =
    "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface address=\"127.0.0.1\" "
    "multicast=\"true\"/></Interfaces><AllowMulticast>spdp</AllowMulticast></General><Discovery>"
    "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>119</MaxAutoParticipantIndex><Peers><Peer "
    "address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";

/* ROS 2's default QoS (reliable, keep last 10), XCDR1 as rmw writes it; durability as given. */
static dds_qos_t* ros2_qos(dds_durability_kind_t durability) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, durability);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 64);
  const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(q, 1, xcdr1);
  return q;
}

/* Takes the next sample of r that keep() accepts into *out, waiting up to kTimeout. */
static int take(dds_entity_t ws, dds_entity_t r, void* out, size_t size, int (*keep)(const void*, int), int arg) {
  const dds_time_t deadline = dds_time() + kTimeout;
  while (dds_time() < deadline) {
    void* samples[1] = {NULL};
    dds_sample_info_t info;
    const dds_return_t n = dds_take(r, samples, &info, 1, 1);
    if (n > 0) {
      const int ok = info.valid_data && keep(samples[0], arg);
      if (ok) memcpy(out, samples[0], size);
      dds_return_loan(r, samples, n);
      if (ok) return 1;
      continue;
    }
    dds_waitset_wait(ws, NULL, 0, DDS_MSECS(100));
  }
  return 0;
}

static int of_agent(const void* s, int agent);

/* Every writer matched to r announces "typehash=<hash>;" in its USER_DATA. */
static int announces(dds_entity_t r, const char* hash) {
  char want[128];
  snprintf(want, sizeof want, "typehash=%s;", hash);
  dds_instance_handle_t writers[64];
  const dds_return_t n = dds_get_matched_publications(r, writers, 64);
  if (n <= 0) return !fail("no writer of rt/coplan/measurement is matched");
  for (dds_return_t i = 0; i < n; ++i) {
    dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(r, writers[i]);
    void* data = NULL;
    size_t size = 0;
    const int ok =
        e && e->qos && dds_qget_userdata(e->qos, &data, &size) && size == strlen(want) && memcmp(data, want, size) == 0;
    if (!ok)
      fprintf(stderr, "coplan_ros2_client: a writer of rt/coplan/measurement announces '%.*s', not '%s'\n", (int)size,
              data ? (const char*)data : "", want);
    dds_free(data);
    if (e) dds_builtintopic_free_endpoint(e);
    if (!ok) return 0;
  }
  fprintf(stderr, "coplan_ros2_client: its %d writers of rt/coplan/measurement announce %s\n", (int)n, want);
  return 1;
}
/* Takes a queued reading of the agent into *out without waiting; 0 when none is queued. */
static int latest(dds_entity_t r, coplan_msgs_msg_dds__Measurement_* out, int agent) {
  for (;;) {
    void* samples[1] = {NULL};
    dds_sample_info_t info;
    const dds_return_t n = dds_take(r, samples, &info, 1, 1);
    if (n <= 0) return 0;
    const int ok = info.valid_data && of_agent(samples[0], agent);
    if (ok) memcpy(out, samples[0], sizeof *out);
    dds_return_loan(r, samples, n);
    if (ok) return 1;
  }
}

static int of_agent(const void* s, int agent) {
  const coplan_msgs_msg_dds__Measurement_* m = s;
  return m->agent_id == agent && m->valid;
}
static int wp_of_agent(const void* s, int agent) {
  return ((const coplan_msgs_msg_dds__Waypoint_*)s)->agent_id == agent;
}

/* The latched maps for ROS 2 tools: their sizes agree and the occupancy values are ROS 2's. */
static int read_maps(dds_entity_t pp, dds_entity_t ws) {
  const dds_entity_t to = dds_create_topic(pp, &nav_msgs_msg_dds__OccupancyGrid__desc, "rt/coplan/map", NULL, NULL);
  const dds_entity_t tg = dds_create_topic(pp, &grid_map_msgs_msg_dds__GridMap__desc, "rt/coplan/grid_map", NULL, NULL);
  dds_qos_t* latched = ros2_qos(DDS_DURABILITY_TRANSIENT_LOCAL);
  const dds_entity_t ro = dds_create_reader(pp, to, latched, NULL), rg = dds_create_reader(pp, tg, latched, NULL);
  dds_delete_qos(latched);
  if (ro < 0 || rg < 0) return fail("cannot create the map readers");
  dds_waitset_attach(ws, dds_create_readcondition(ro, DDS_ANY_STATE), 0);
  dds_waitset_attach(ws, dds_create_readcondition(rg, DDS_ANY_STATE), 0);
  void* samples[1] = {NULL};
  dds_sample_info_t info;
  int ok = 0;
  for (const dds_time_t until = dds_time() + kTimeout; !ok && dds_time() < until;) {
    if (dds_take(ro, samples, &info, 1, 1) > 0) {
      const nav_msgs_msg_dds__OccupancyGrid_* g = samples[0];
      int in_range = 1, positive = 0;
      for (uint32_t i = 0; i < g->data._length; ++i) {
        const int v = (int8_t)g->data._buffer[i];
        in_range = in_range && v >= -1 && v <= 100;
        positive += v > 0;
      }
      ok = info.valid_data && g->data._length == g->info.width * g->info.height && g->info.width > 0 && in_range &&
           positive > 0 && g->info.resolution > 0;
      fprintf(stderr, "coplan_ros2_client: rt/coplan/map: a %u x %u OccupancyGrid of %.4f m cells, %d cells above 0\n",
              g->info.width, g->info.height, g->info.resolution, positive);
      dds_return_loan(ro, samples, 1);
      if (!ok) return fail("the OccupancyGrid is not what ROS 2 map tools read");
    } else {
      dds_waitset_wait(ws, NULL, 0, DDS_MSECS(100));
    }
  }
  if (!ok) return fail("no OccupancyGrid on rt/coplan/map");
  ok = 0;
  for (const dds_time_t until = dds_time() + kTimeout; !ok && dds_time() < until;) {
    if (dds_take(rg, samples, &info, 1, 1) > 0) {
      const grid_map_msgs_msg_dds__GridMap_* g = samples[0];
      const double cells = (g->info.length_x / g->info.resolution) * (g->info.length_y / g->info.resolution);
      ok = info.valid_data && g->layers._length >= 1 && strcmp(g->layers._buffer[0], "mean") == 0 &&
           g->data._length == g->layers._length && fabs(g->data._buffer[0].data._length - cells) < 0.5;
      fprintf(stderr, "coplan_ros2_client: rt/coplan/grid_map: a GridMap of %u layers, the first '%s' of %u cells\n",
              g->layers._length, g->layers._length ? g->layers._buffer[0] : "",
              g->data._length ? g->data._buffer[0].data._length : 0);
      dds_return_loan(rg, samples, 1);
      if (!ok) return fail("the GridMap is not what grid_map's tools read");
    } else {
      dds_waitset_wait(ws, NULL, 0, DDS_MSECS(100));
    }
  }
  return ok ? 1 : fail("no GridMap on rt/coplan/grid_map");
}

int main(int argc, char** argv) {
  if (argc != 4) return fail("usage: coplan_ros2_client DOMAIN AGENT TYPEHASH");
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const int agent = atoi(argv[2]);
  const dds_entity_t dom = dds_create_domain(domain, kConfig);
  if (dom < 0) return fail("cannot create the domain");
  const dds_entity_t pp = dds_create_participant(domain, NULL, NULL);
  if (pp < 0) return fail("cannot create a participant");
  const dds_entity_t tm =
      dds_create_topic(pp, &coplan_msgs_msg_dds__Measurement__desc, "rt/coplan/measurement", NULL, NULL);
  const dds_entity_t tw = dds_create_topic(pp, &coplan_msgs_msg_dds__Waypoint__desc, "rt/coplan/waypoint", NULL, NULL);
  if (tm < 0 || tw < 0) return fail("cannot create the topics");
  dds_qos_t* volatile_qos = ros2_qos(DDS_DURABILITY_VOLATILE);
  dds_qos_t* latched_qos = ros2_qos(DDS_DURABILITY_TRANSIENT_LOCAL);
  const dds_entity_t rm = dds_create_reader(pp, tm, volatile_qos, NULL);
  const dds_entity_t rw = dds_create_reader(pp, tw, volatile_qos, NULL);
  const dds_entity_t ww = dds_create_writer(pp, tw, latched_qos, NULL);
  dds_delete_qos(volatile_qos);
  dds_delete_qos(latched_qos);
  if (rm < 0 || rw < 0 || ww < 0) return fail("cannot create the readers and the writer");
  const dds_entity_t ws = dds_create_waitset(pp);
  dds_waitset_attach(ws, dds_create_readcondition(rm, DDS_ANY_STATE), 0);
  dds_waitset_attach(ws, dds_create_readcondition(rw, DDS_ANY_STATE), 0);

  /* The planner's waypoint for the agent: its formation and speed limit. */
  coplan_msgs_msg_dds__Waypoint_ planned;
  if (!take(ws, rw, &planned, sizeof planned, wp_of_agent, agent))
    return fail("no waypoint of the planner for the agent on rt/coplan/waypoint");
  coplan_msgs_msg_dds__Measurement_ m;
  if (!take(ws, rm, &m, sizeof m, of_agent, agent)) return fail("no reading of the agent on rt/coplan/measurement");
  if (!announces(rm, argv[3])) return 1;
  /* The newest queued: the mission went on while this client waited for the planner. */
  for (coplan_msgs_msg_dds__Measurement_ newer; latest(rm, &newer, agent);) m = newer;
  /* The agents' waypoint readers (the mission's: reliable, transient-local) match this writer. */
  dds_publication_matched_status_t pm = {0};
  for (const dds_time_t until = dds_time() + kTimeout; pm.current_count == 0 && dds_time() < until;) {
    dds_get_publication_matched_status(ww, &pm);
    if (pm.current_count == 0) dds_sleepfor(DDS_MSECS(10));
  }
  if (pm.current_count == 0) return fail("no reader of the mission matched this client's rt/coplan/waypoint writer");
  fprintf(stderr, "coplan_ros2_client: %u readers of rt/coplan/waypoint matched\n", pm.current_count);
  const double hold_x = m.x_m, hold_y = m.y_m;
  const int first = m.step + kLead;
  for (int k = first; k < first + kHeld; ++k) {
    coplan_msgs_msg_dds__Waypoint_ w = planned;
    w.agent_id = agent;
    w.step = k;
    w.stamp_ns = m.stamp_ns;
    w.x_m = hold_x;
    w.y_m = hold_y;
    if (dds_write(ww, &w) != DDS_RETCODE_OK) return fail("cannot write a waypoint");
  }
  fprintf(stderr, "coplan_ros2_client: agent %d read at (%.4f, %.4f) at step %d; told to hold there for steps %d..%d\n",
          agent, hold_x, hold_y, m.step, first, first + kHeld - 1);
  /* Its readings of kChecked held steps are taken at the held place. An agent follows the oldest
   * waypoint queued of its next step or a later one: these, written before the planner's, run a
   * step ahead of it (first's is taken for first - 1), so the last held step is the one before last. */
  const int last = first + kHeld - 2;
  int checked = 0;
  while (checked < kChecked) {
    if (!take(ws, rm, &m, sizeof m, of_agent, agent)) return fail("the agent's readings stopped");
    if (m.step <= last - kChecked) continue;
    if (m.step > last) break;
    const double off = hypot(m.x_m - hold_x, m.y_m - hold_y);
    if (off > kAt) {
      fprintf(stderr, "coplan_ros2_client: at step %d the agent read at (%.6f, %.6f), %.3g m from where it was told\n",
              m.step, m.x_m, m.y_m, off);
      return 1;
    }
    ++checked;
  }
  if (checked < kChecked) return fail("the agent's readings of the held steps did not all arrive");
  fprintf(stderr, "coplan_ros2_client: the agent held where it was told for steps %d..%d: the mission obeyed\n",
          last - kChecked + 1, last);
  if (!read_maps(pp, ws)) return 1;
  dds_delete(pp);
  dds_delete(dom);
  return 0;
}
