# RT12e with the Magic Formula 5.2 property file examples/rt12e_tyre.tir (docs/tyres.md,
# "RT12e with a property file"). Everything but the tyres' lateral law is
# examples/rt12e_vehicle.yaml (same values, same sources); the lateral force comes from
# the property file, whose coefficients are assumed (the thesis gives the tyre's size,
# its vertical rate and that it ran MF 5.2, but no coefficient): see the file's header.
# The vehicle's radius and vertical rate are stated, so they win over the file's.
# RT12e Formula Student car (PWR Racing Team, Wroclaw 2021).
# Source: L. Kostrzewski, "Influence analysis of the damper parameters adjustment to the
# Formula Student vehicle lateral dynamic performance", MSc thesis, Wroclaw 2021,
# tables 2-4 and section 5.1, converted to SI (docs/references.md).
# "assumed" marks values the thesis does not give. Checks made on the source numbers:
# - "CG x = 0.793 m from the rear axle" gives 52 % front, against the stated 48 %; measured
#   from the FRONT axle it gives 0.732/1.525 = 48 %, so the 48 % is used.
# - With MR = 1 (assumed) the rear ride frequency with the tyre in series is 4.37 Hz
#   (thesis 4.4 Hz); the front gives 3.64 Hz (thesis 3.99 Hz).
# - The anti-roll bar rates are taken as roll stiffness at the axle. With them the model's
#   roll gradient is about 0.4 deg/g, against 0.69 deg/g simulated and 0.7 measured in the
#   thesis: the printed bar rates are probably the bars' own torsional rates (their motion
#   ratio to the wheels is not given), so treat them with care.
name: RT12e (MF 5.2 tyre)
sprung_mass: 197.0                # [kg] table 2 (total 260 kg with driver, unsprung 63 kg)
wheelbase: 1.525                  # [m] table 2
weight_distribution_front: 0.48   # [-] table 2 (total-mass share, used for the sprung mass: assumed equal)
cg_height: 0.285                  # [m] table 2
inertia: {roll: 18.0, pitch: 65.0, yaw: 80.0}   # [kg m^2] assumed (scaled from a 200 kg FS body)
steering_ratio: 3.18              # [-] section 5.1: 35 deg steering-wheel angle for 11 deg front wheel angle
aero:
  cl_a: 4.55                      # [m^2] table 2: downforce coefficient 3.5 x frontal area 1.3 m^2
  cd_a: 1.69                      # [m^2] table 2: drag coefficient 1.3 x 1.3 m^2
  balance_front: 0.45             # [-] assumed
  air_density: 1.225              # [kg/m^3] standard air
front:
  track: 1.200                    # [m] table 2
  unsprung_mass: 15.75            # [kg] 63 kg / 4 (table 2; front/rear split assumed equal)
  spring_rate: 32400              # [N/m] table 3: main spring 32.4 N/mm
  motion_ratio: 1.0               # [-] assumed (see the ride-frequency check above)
  anti_roll_stiffness: 41654      # [N m/rad] table 3: 727 N m/deg (see the note above)
  roll_centre_height: 0.03        # [m] assumed
  damper_stroke: 0.057            # [m] section 4.2: Ohlins TTX25 MkII, 57 mm stroke
  tyre:
    model: tir
    file: rt12e_tyre.tir          # MF 5.2 (Hoosier 16x7.5-10 R25B; coefficients assumed)
    radius: 0.203                 # [m] assumed: Hoosier 16x7.5-10 R25B (16 in diameter, section 4.1)
    vertical_rate: 104000         # [N/m] table 3: 104 N/mm
    vertical_damping: 0           # [N s/m] assumed
  damper:                         # table 4, click 15: 1.05 N/(mm/s) linearised over 20-100 mm/s
    model: four_way
    low_speed_compression: 1050   # [N s/m] table 4
    low_speed_rebound: 1050       # [N s/m] table 4 (same setting both ways)
    high_speed_compression: 700   # [N s/m] assumed
    high_speed_rebound: 700       # [N s/m] assumed
    knee_compression: 0.10        # [m/s] section 4.2: knees at or above 100 mm/s for these settings
    knee_rebound: 0.10            # [m/s] section 4.2
rear:
  track: 1.180                    # [m] table 2
  unsprung_mass: 15.75            # [kg] 63 kg / 4 (assumed equal split)
  spring_rate: 61200              # [N/m] table 3: 61.2 N/mm
  motion_ratio: 1.0               # [-] assumed
  anti_roll_stiffness: 59932      # [N m/rad] table 3: 1046 N m/deg (see the note above)
  roll_centre_height: 0.05        # [m] assumed
  damper_stroke: 0.057            # [m] section 4.2
  tyre:
    model: tir
    file: rt12e_tyre.tir          # MF 5.2 (Hoosier 16x7.5-10 R25B; coefficients assumed)
    radius: 0.203                 # [m] assumed
    vertical_rate: 104000         # [N/m] table 3
    vertical_damping: 0           # [N s/m] assumed
  damper:                         # table 4, click 15
    model: four_way
    low_speed_compression: 1050   # [N s/m] table 4
    low_speed_rebound: 1050       # [N s/m] table 4
    high_speed_compression: 700   # [N s/m] assumed
    high_speed_rebound: 700       # [N s/m] assumed
    knee_compression: 0.10        # [m/s] section 4.2
    knee_rebound: 0.10            # [m/s] section 4.2
