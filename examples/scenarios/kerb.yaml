# A 25 mm half-sine kerb, 0.4 m long, under the left wheels only, at 15 m/s on a flat road:
# a roll input on the full car; the quarter car runs on the kerb's track, the half car on the
# side that meets it (front, then rear wheelbase/speed later).
# damperopt simulate examples/ure05e_vehicle.yaml examples/scenarios/kerb.yaml --model quarter|half|full
kind: kerb
speed: 15.0            # [m/s]
kerb: {shape: half_sine, height: 0.025, length: 0.4, tracks: left}   # shape: half_sine | step | ramp
before: 0.2            # [s] before the front wheels reach the kerb
duration: 2.0          # [s] the whole run
tolerance: 0.05        # [-] settling band of the body (+-5 % of its largest excursion)
# road: {kind: iso8608, class: B, length: 60, dx: 0.01, seed: 1}   # a rough road around the kerb
