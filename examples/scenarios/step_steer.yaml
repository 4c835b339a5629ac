# ISO 7401 step steer of the URE05e study: 58 km/h, 90 deg at the steering wheel.
# damperopt simulate VEHICLE examples/scenarios/step_steer.yaml --model full
kind: step_steer
speed: 16.1                # [m/s]
steering_wheel_angle: 90   # [deg]
delay: 0.5                 # [s]
ramp_time: 0.1             # [s]
duration: 3.0              # [s]
step: 0.001                # [s]
