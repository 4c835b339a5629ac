# A ramp steer: 20 m/s, the steering wheel turned at 45 deg/s up to 90 deg.
# damperopt simulate VEHICLE examples/scenarios/ramp_steer.yaml --model full
kind: ramp_steer
speed: 20.0                # [m/s]
steering_wheel_angle: 90   # [deg]
steering_wheel_rate: 45    # [deg/s]
delay: 0.5                 # [s]
duration: 4.0              # [s]
step: 0.001                # [s]
