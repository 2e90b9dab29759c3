	# Reaction strategy (cdi-reaction): what happens when a collision latches.
#   reflex:       eq. 16, τ = Kp (r − r0) + ĝ(q) + τ̂_f until every residual is
#                 back in its band, then hold still under gravity compensation
#                 (resume on an OPERATOR RESUME message)
#   stop:         hold where the arm was at detection
#   zero_gravity: τ = ĝ(q) + τ̂_f — the arm yields
#   none:         keep tracking (baseline)
strategy: stop
reflex_kp: [2.0, 2.0]        # eq. 16 Kp [−]; larger escapes faster, vibrates more
hold_kp: [200.0, 100.0]      # hold spring [N·m/rad]
hold_kd: [20.0, 10.0]        # hold damping [N·m·s/rad]
post_reflex_retreat: 0.02    # hold target beyond the reflex exit, along the escape [rad]
