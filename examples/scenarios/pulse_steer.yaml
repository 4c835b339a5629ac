# A pulse steer: one 0.4 s sine period of 30 deg at the steering wheel, 20 m/s.
# damperopt simulate VEHICLE examples/scenarios/pulse_steer.yaml --model full
kind: pulse_steer
speed: 20.0                # [m/s]
steering_wheel_angle: 30   # [deg]
period: 0.4                # [s]
delay: 0.5                 # [s]
duration: 3.0              # [s]
step: 0.001                # [s]
