# The URE05e damper study (S. van Rijk, TU Eindhoven 2010, chapters 3-4) as a job.
# The full-vehicle model of the study is not published: the vehicle file marks every assumed
# value, and docs/validation-ure05e.md compares this job's windows with the study's.
name: ure05e-2010
vehicle_file: ure05e_vehicle.yaml
model: full
scenarios:
  # straight line at 20 m/s on the study's road, S(n) = 2e-6 n^-2 (eq. 3.1), 1234 m as in its MATLAB
  - name: straight
    kind: straight_line
    speed: 20.0
    settle: 1.0
    duration: 20.0
    road: {kind: psd, c: 2.0e-6, w: 2, length: 1234, dx: 0.05, seed: 1, tracks: correlated, track_width: 1.2}
  # skidpad on the 8.3 m line, both directions, on the same kind of road mapped onto the circle
  # (appendix B). The study drove 11 m/s (1.49 g); with the assumed tyres (mu 1.6, load
  # sensitive) the car slides there, so this job runs 10 m/s (1.23 g).
  - name: skidpad
    kind: skidpad
    radius: 8.3
    speed: 10.0
    direction: both
    settle: 3.0
    duration: 15.0
    road: {kind: psd, c: 2.0e-6, w: 2, length: 600, dx: 0.05, seed: 2, tracks: correlated, track_width: 1.2}
  # J-turn at 58 km/h (16.1 m/s) as the constraint, with the Milliken limits below. The study's
  # 90 deg steering-wheel angle is a 20 deg road-wheel step at the assumed steering ratio 4.5,
  # beyond the tyres; 20 deg (4.4 deg at the road wheels, ~1.25 g) keeps the test in its range.
  - name: jturn
    kind: step_steer
    speed: 16.1
    steering_wheel_angle: 20
    ramp_time: 0.1
    duration: 3.0
    role: constraint
search:
  axles: [front, rear]
  coupled: false
  damper_model: dual_rate
  parameters:
    c: [1000, 8000]        # [N s/m]
    e_d: [-0.6, 0.8]       # [-]
    knee: [0.02, 0.10]     # [m/s]
  method: grid
  grid: {c: 8, e_d: 5, knee: 3}
  max_evaluations: 5000
objective: {metric: fz_dlc, wheels: searched_axles}
constraints:
  step_steer: {yaw_overshoot: 0.15, yaw_response_time: 0.2, yaw_settling_time: 0.7,
               ay_overshoot: 0.20, ay_response_time: 0.4, ay_settling_time: 0.7}
  travel_peak: stroke
window: {tolerance: 0.02, points: 11}
revalving: {velocities: [0.0125, 0.025, 0.05, 0.075, 0.1, 0.15, 0.2, 0.25, 0.3]}
