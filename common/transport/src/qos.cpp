#include "coplan/qos.hpp"

#include <cstring>

namespace coplan {

const TopicQos& QosFor(wire::TopicKind k) {
  // Every topic is reliable and transient-local: a reader that matches a writer while a burst is
  // in flight still gets the whole burst (a volatile Cyclone reader that syncs on the writer's
  // first heartbeat drops what was sent between match and that heartbeat: measured 6 of 10
  // Fast->Cyclone runs losing part of a 32-sample burst), and a late or restarted process gets
  // the latest sample of every instance.
  //                      reliable transient depth instances per-inst large
  static const TopicQos table[wire::kTopicKinds] = {
      /* Measurement    */ {true, true, 8, 128, 8, false},
      /* AgentStatus    */ {true, true, 1, 128, 1, false},
      /* CenterEstimate */ {true, true, 8, 128, 8, false},
      /* Parameters     */ {true, true, 1, 128, 1, false},
      /* MapProbe       */ {true, true, 8, 128, 8, false},
      /* FieldMap       */ {true, true, 2, 32, 2, true},
      /* Waypoint       */ {true, true, 8, 128, 8, false},
      /* ConsensusMsg   */ {true, true, 32, 128, 32, false},
  };
  return table[static_cast<int>(k)];
}

namespace wire {

const char* TopicName(TopicKind k) {
  static const char* names[kTopicKinds] = {
#define COPLAN_NAME(Type) Traits<Type>::topic,
      COPLAN_ALL_TYPES(COPLAN_NAME)
#undef COPLAN_NAME
  };
  return names[static_cast<int>(k)];
}

const char* TypeName(TopicKind k) {
  static const char* names[kTopicKinds] = {
#define COPLAN_NAME(Type) Traits<Type>::type_name,
      COPLAN_ALL_TYPES(COPLAN_NAME)
#undef COPLAN_NAME
  };
  return names[static_cast<int>(k)];
}

bool ParseTopic(const std::string& name, TopicKind* k) {
  for (int i = 0; i < kTopicKinds; ++i) {
    const char* full = TopicName(static_cast<TopicKind>(i));
    if (name == full || name == full + std::strlen("coplan/")) {
      *k = static_cast<TopicKind>(i);
      return true;
    }
  }
  return false;
}

}  // namespace wire
}  // namespace coplan
