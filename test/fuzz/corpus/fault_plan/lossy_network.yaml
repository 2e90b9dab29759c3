# The lossy network of issue #11's acceptance test: on every channel and at
# every cdi receiver, 5 % independent loss, 1 % duplicates and 1 % reordering
# (a datagram held back until the channel's next one). lcm-logger is not a
# cdi process, so the log still gets every datagram sent, re-sent copies too.
seed: 11
network:
  - channels: ["*"]
    drop: 0.05
    duplicate: 0.01
    reorder: 0.01
