# A ramp steer at the URE05e study's 58 km/h: the steering wheel turned at 45 deg/s up to
# 20 deg (at 20 m/s, or to 90 deg, the example car spins: simulate reports it and exits 1).
# damperopt simulate VEHICLE examples/scenarios/ramp_steer.yaml --model full
kind: ramp_steer
speed: 16.1                # [m/s]
steering_wheel_angle: 20   # [deg]
steering_wheel_rate: 45    # [deg/s]
delay: 0.5                 # [s]
duration: 4.0              # [s]
step: 0.001                # [s]
