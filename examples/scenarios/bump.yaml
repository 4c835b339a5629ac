# A 30 mm half-sine bump, 0.5 m long, 10 m into a flat road, at 10 m/s (both tracks).
# damperopt simulate examples/ure05e_vehicle.yaml examples/scenarios/bump.yaml --model quarter|half
kind: bump
speed: 10.0            # [m/s]
duration: 3.0          # [s]
tolerance: 0.02        # [-] settling band of the body after the bump
road:
  kind: flat
  length: 40
  dx: 0.01
  events: [{kind: bump, at: 10.0, length: 0.5, height: 0.03}]
