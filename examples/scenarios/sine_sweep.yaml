# A steering sine sweep, 0.2 to 2 Hz over 20 s, 20 deg at the steering wheel, 20 m/s.
# damperopt simulate VEHICLE examples/scenarios/sine_sweep.yaml --model full
kind: sine_sweep
speed: 20.0                # [m/s]
steering_wheel_angle: 20   # [deg]
f_start: 0.2               # [Hz]
f_end: 2.0                 # [Hz]
duration: 20.0             # [s]
step: 0.002                # [s]
