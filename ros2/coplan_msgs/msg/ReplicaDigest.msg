# coplan ReplicaDigest: made by tools/ros2_msgs.py from idl/coplan.idl (do not edit; run the script).
# A replicated agent's replica over its latest steps (agent <-> agent; the replicated ensemble,
# estimator.kind = ensemble with fusion.mode = consensus): for each step first_step..step, the
# digest of its state after that step and whose readings it assimilated there. Every agent
# compares it with its own replica's, and conforms to the lowest live agent's.
int32 agent_id  # sender
int32 step  # the window's newest step
int64 stamp_ns
int32 first_step  # the window's first step
uint64[] digests  # step - first_step + 1 digests (MissionPipeline::Digest), oldest first
uint32 words_per_step  # ceil(agents / 64)
uint64[] used  # words_per_step words per step, oldest first: bit a % 64 of word a / 64 = agent a's reading assimilated
int32[] wanted  # pairs (step, agent): readings the sender lacks that the reference used (sent again by it)
bool wants_history  # a restarted agent (its window empty: first_step = step + 1) asks for a ReplicaHistory
