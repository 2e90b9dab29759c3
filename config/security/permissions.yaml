# Which process may publish which channel on cdi's authenticated bus
# (messages/include/cdi/messages/auth.h, docs/guides/security.md). The
# process is the sender id in every datagram's signed trailer; a channel is
# a base name of messages/channels.json (without the run's
# prefix), NAME_* for the per-observer channels. A receiver refuses a
# datagram whose sender is not listed (unknown sender) or may not publish on
# its channel (not permitted), and counts it. This table is built into every
# process (Permissions::Defaults, kept equal by a unit test) and serves every
# run mode: lockstep, real time, one host or several, replay and imports;
# give another with --permissions.
publishers:
  - process: plant        # the arm: measured state and the simulator's truth
    channels: [ARM_STATE, GROUND_TRUTH, HEALTH]
  - process: reaction     # the controller: the only source of commands
    channels: [ARM_COMMAND, REACTION_STATUS, HEALTH]
  - process: observer     # detection: statuses and events per observer
    channels: [OBSERVER_STATUS_*, COLLISION_EVENT_*, HEALTH]
  - process: launcher     # the operator (cdi-run): the only one who may RESUME, reset or stop
    channels: [OPERATOR, HEALTH]
  - process: import       # cdi-import: a recording standing in for the plant
    channels: [ARM_STATE, GROUND_TRUTH]
