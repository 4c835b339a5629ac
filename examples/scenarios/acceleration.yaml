# Full-throttle acceleration at 0.8 g (7.8 m/s^2) from 10 m/s: 0.1 s ramp-in, 1.2 s hold,
# 0.2 s release, on a flat road; the rear's anti_squat share goes through the links.
# damperopt simulate examples/ure05e_vehicle.yaml examples/scenarios/acceleration.yaml --model half|full
kind: acceleration
speed: 10.0            # [m/s]
a_x: 7.8               # [m/s^2]
start: 0.2             # [s]
ramp: 0.1              # [s]
hold: 1.2              # [s]
release: 0.2           # [s]
duration: 3.0          # [s]
