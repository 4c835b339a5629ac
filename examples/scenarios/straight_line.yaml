# The URE05e study's straight line: 20 m/s over its road S(n) = 2e-6 n^-2 (ISO 8608 class C).
# damperopt simulate examples/ure05e_vehicle.yaml examples/scenarios/straight_line.yaml --model quarter|half|full
kind: straight_line
speed: 20.0            # [m/s]
settle: 2.0            # [s] discarded before the metrics
duration: 20.0         # [s]
step: 0.001            # [s] (the full car takes at most 0.01)
road: {kind: psd, c: 2.0e-6, w: 2, length: 500, dx: 0.05, seed: 1, tracks: correlated, track_width: 1.2}
