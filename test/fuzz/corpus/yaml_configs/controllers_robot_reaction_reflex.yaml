�# Reaction strategy for any robot of config/robots/ (the strategies of
# reaction_reflex.yaml), one value for every joint.
strategy: reflex
reflex_kp: 2.0               # eq. 16 Kp [−]
hold_kp: 200.0               # hold spring [N·m/rad]
hold_kd: 20.0                # hold damping [N·m·s/rad]
post_reflex_retreat: 0.02    # hold target beyond the reflex exit, along the escape [rad]
