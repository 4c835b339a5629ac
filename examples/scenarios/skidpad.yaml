# The Formula Student skidpad: 8.3 m radius at 9 m/s (1 g), clockwise, on the
# study's road mapped onto the circle. damperopt simulate VEHICLE examples/scenarios/skidpad.yaml --model full
kind: skidpad
radius: 8.3            # [m] path of the car's centre
speed: 9.0             # [m/s] (a_y = 9.8 m/s^2; 11 m/s slides the URE05e example on its tyres)
direction: clockwise   # clockwise | counterclockwise | both
transition: 1.0        # [s]
settle: 2.0            # [s]
duration: 10.0         # [s] of steady cornering
step: 0.002            # [s]
road: {kind: psd, c: 2.0e-6, w: 2, length: 400, dx: 0.05, seed: 1, tracks: correlated, track_width: 1.2}
