# A small quarter-car job: the URE05e front and rear corners (van Rijk 2010, table 3.1) on the
# study's road at 20 m/s, searching a linear damper's coefficient for the least
# tyre-load fluctuation. Runs in seconds; the service tests use it.
name: ure05e-quarter-linear
vehicle_file: ure05e_vehicle.yaml
model: quarter
scenarios:
  - {name: straight, kind: straight_line, speed: 20, settle: 2.0, duration: 30.0,
     road: {kind: psd, c: 2.0e-6, w: 2, length: 700, dx: 0.05, seed: 1}}
search:
  axles: [front, rear]
  damper_model: linear
  parameters: {c: [1000, 8000]}
  method: grid
  grid: {c: 15}
objective: {metric: fz_dlc, wheels: searched_axles}
window: {tolerance: 0.02, points: 15}
