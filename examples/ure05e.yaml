# The URE05e damper study (S. van Rijk, TU Eindhoven 2010, chapters 3-4) as a job.
# The full-vehicle model of the study is not published: the vehicle file marks every assumed
# value, and docs/validation-ure05e.md compares this job's windows with the study's.
name: ure05e-2010
vehicle_file: ure05e_vehicle.yaml
model: full
scenarios:
  # straight line at 20 m/s on the study's road, S(n) = 2e-6 n^-2 (eq. 3.1); 400 m of it (the study's
  # MATLAB runs 1234 m) to keep the job's run time within budget
  - name: straight
    kind: straight_line
    speed: 20.0
    settle: 1.0
    duration: 10.0
    road: {kind: psd, c: 2.0e-6, w: 2, length: 400, dx: 0.05, seed: 1, tracks: correlated, track_width: 1.2}
    weight: 0.4
  # skidpad on the 8.3 m line, both directions, on the same kind of road mapped onto the circle
  # (appendix B). The study drove 11 m/s (1.49 g); with the assumed tyres (mu 1.6, load
  # sensitive, rear more roll-stiff than the front) the car slides there and at 10 m/s, so
  # this job runs 9.5 m/s (1.11 g).
  - name: skidpad
    kind: skidpad
    radius: 8.3
    speed: 9.5
    direction: both
    settle: 3.0
    duration: 8.0
    road: {kind: psd, c: 2.0e-6, w: 2, length: 600, dx: 0.05, seed: 2, tracks: correlated, track_width: 1.2}
    weight: 0.35
  # Body control after a kerb: a one-sided 25 mm half-sine kerb, 0.4 m long, at 15 m/s (a
  # rounded FS kerb taken with the left wheels). Two terms: the peak vertical body
  # acceleration (harshness, set by the high-speed damping and the knee) and the body's
  # settling (low-speed damping). Weights are shares of the baseline-normalised objective.
  - name: kerb
    kind: kerb
    speed: 15.0
    kerb: {shape: half_sine, height: 0.025, length: 0.4, tracks: left}
    duration: 1.5
    step: 0.002
    metric: body_acc_peak
    weight: 0.15
  - name: kerb_settle
    kind: kerb
    speed: 15.0
    kerb: {shape: half_sine, height: 0.025, length: 0.4, tracks: left}
    duration: 1.5
    step: 0.002
    metric: settling_time
    weight: 0.1
  # Braking at 1.2 g (ramp-in 0.15 s) as a constraint: the pitch may overshoot its closed-form
  # equilibrium (0.0283 rad with anti_dive 0, docs/scenarios.md) by at most 10 %.
  - name: braking
    kind: braking
    speed: 20.0
    a_x: 11.8
    ramp: 0.15
    hold: 0.8
    release: 0.15
    duration: 2.0
    step: 0.002
    role: constraint
  # J-turn at 58 km/h (16.1 m/s) as the constraint, with the Milliken limits below. The study's
  # 90 deg at the steering wheel is a 20 deg road-wheel step at the assumed ratio 4.5: the car
  # spins at every damper setting (reported as a spin). From 23 deg the car reaches no steady
  # state or spins; at 21-22 deg it holds but misses the 0.4 s lateral-acceleration response
  # time at every setting; 20 deg (4.4 deg at the road wheels, 1.30 g) is the most severe J-turn
  # the car holds within the limits, its a_y response time within 10 % of the limit
  # (docs/validation-ure05e.md).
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
    knee: [0.01, 0.15]     # [m/s]
    c_high: [300, 4000]    # [N s/m]
  method: grid
  grid: {c: 4, e_d: 3, knee: 3, c_high: 3}
  max_evaluations: 5000
objective: {metric: fz_dlc, wheels: searched_axles, normalise: baseline}
constraints:
  step_steer: {yaw_overshoot: 0.15, yaw_response_time: 0.2, yaw_settling_time: 0.7,
               ay_overshoot: 0.20, ay_response_time: 0.4, ay_settling_time: 0.7}
  travel_peak: stroke
  metrics:
    - {scenario: braking, metric: pitch_peak, max: 0.0311}   # [rad] 1.10 x the equilibrium 0.0283
window: {tolerance: 0.02, points: 11}
revalving: {velocities: [0.0125, 0.025, 0.05, 0.075, 0.1, 0.15, 0.2, 0.25, 0.3]}
