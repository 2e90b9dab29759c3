# Everything the injector can do at once, for soak runs: bursts of loss
# (Gilbert–Elliott, mean burst 1/exit = 3 datagrams, 1 % of the time bad),
# independent loss, duplicates, reordering, delays of 1–3 ms and corrupted
# bytes (caught by the wire checksum, counted, never applied).
seed: 12
network:
  - channels: ["*"]
    drop: 0.02
    burst: {enter: 0.004, exit: 0.33, drop: 1.0}
    duplicate: 0.01
    reorder: 0.01
    delay: {probability: 0.02, fixed: 0.001, jitter: 0.002}
    corrupt: {probability: 0.01, bytes: 2}
