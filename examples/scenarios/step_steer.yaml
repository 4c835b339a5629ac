# ISO 7401 step steer at the URE05e study's 58 km/h, 20 deg at the steering wheel (the study's
# 90 deg J-turn spins the example car: simulate reports it and exits 1).
# damperopt simulate VEHICLE examples/scenarios/step_steer.yaml --model full
kind: step_steer
speed: 16.1                # [m/s]
steering_wheel_angle: 20   # [deg]
delay: 0.5                 # [s]
ramp_time: 0.1             # [s]
duration: 3.0              # [s]
step: 0.001                # [s]
