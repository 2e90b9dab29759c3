�# No reaction (keep tracking) for any robot of config/robots/ (as
# reaction_none.yaml); the hold gains serve the watchdog's safe stop.
strategy: none
reflex_kp: 2.0               # eq. 16 Kp [−]
hold_kp: 200.0               # hold spring [N·m/rad]
hold_kd: 20.0                # hold damping [N·m·s/rad]
post_reflex_retreat: 0.02    # hold target beyond the reflex exit, along the escape [rad]
