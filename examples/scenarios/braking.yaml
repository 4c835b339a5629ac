# Braking at 1.2 g (11.8 m/s^2) from 20 m/s: 0.15 s ramp-in, 1.0 s hold, 0.15 s release, on a
# flat road; the load transfer goes through the springs except each axle's anti_dive share.
# damperopt simulate examples/ure05e_vehicle.yaml examples/scenarios/braking.yaml --model half|full
kind: braking
speed: 20.0            # [m/s] (held constant: the event is short)
a_x: 11.8              # [m/s^2] magnitude; refused beyond mu g of the tyres
start: 0.2             # [s] start of the ramp-in
ramp: 0.15             # [s]
hold: 1.0              # [s]
release: 0.15          # [s]
duration: 3.0          # [s] the whole run
tolerance: 0.05        # [-] settling band of the pitch after the release
