identity:
  detector: {kind: second_order, name: 'second_order', hash: '0123456789abcdef'}
  arm: {name: 'rigid_2link', kind: rigid, joints: 2, hash: '0123456789abcdef'}
  sensor: {name: 'ideal', hash: '0123456789abcdef'}
mode: widened
r0: [0.1, 0.2]
k4: [0.01, 0.02]
k5: [0.5, 0.4]
active_after: 1
