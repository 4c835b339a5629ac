# A 2 km ISO 8608 class C road with correlated tracks 1.2 m apart (a Formula Student track),
# and a half-sine bump on the left track.
road:
  kind: iso8608
  class: C
  waviness: 2.0
  band: [0.011, 2.83]
  length: 2000
  dx: 0.05
  seed: 1
  tracks: correlated
  track_width: 1.2
  events:
    - {kind: bump, at: 1500.0, length: 0.34, height: 0.02, tracks: left}
