# URE05e Formula Student car (University Racing Eindhoven, 2010).
# Sources: S. van Rijk, "Optimization of the Damper Settings of the URE05e", TU Eindhoven
# 2010, table 3.1 (quarter-car data) and chapter 4 (final damper window);
# figures converted to SI (docs/references.md). "assumed" marks values
# the study does not give.
name: URE05e
sprung_mass: 278.2                # [kg] 2 x (69.95 + 69.15), table 3.1 corner masses summed
wheelbase: 1.60                   # [m] assumed (typical FS car)
weight_distribution_front: 0.503  # [-] 69.95 / (69.95 + 69.15), table 3.1
cg_height: 0.30                   # [m] assumed
inertia: {roll: 25.0, pitch: 95.0, yaw: 110.0}   # [kg m^2] assumed
steering_ratio: 4.5               # [-] assumed: the study gives none. An FS rack is quick (4-6): the
                                  # hairpin (R ~ 4.5 m, ~20 deg Ackermann) must be reached within about
                                  # +-100 deg of wheel, hands not crossed. At 4.5 the study's 90 deg J-turn
                                  # is a 20 deg road-wheel step, past the tyres: it spins (docs/validation-ure05e.md)
front:
  track: 1.20                     # [m] assumed
  corner_sprung_mass: 69.95       # [kg] table 3.1, front
  unsprung_mass: 8.5              # [kg] table 3.1, front
  spring_rate: 61000              # [N/m] table 3.1, at the damper
  motion_ratio: 2.0               # [-] chapter 2: wheel travel twice the damper travel
  anti_roll_stiffness: 42100      # [N m/rad] assumed, derived: ch. 2 says both axles have a bar; ch. 5.2.1
                                  # measured front roll 0.6 deg max with the softest front bar (1.8 deg without).
                                  # At an assumed 1.5 g (the skidpad's 1.49 g) the front's share of the roll
                                  # moment, 0.503 m a_y (h - h_rc) = 556 N m, over 0.6 deg is 927 N m/deg; less
                                  # the springs' 192 N m/deg (15250 N/m at the wheel, track 1.2 m) leaves
                                  # 735 N m/deg = 42100 N m/rad (RT12e, Kostrzewski 2021: 727 N m/deg front)
  roll_centre_height: 0.03        # [m] assumed
  anti_dive: 0.0                  # [-] assumed: the study gives no geometry; 0 = the springs carry all pitch transfer
  anti_squat: 0.0                 # [-] assumed, as anti_dive
  damper_stroke: 0.050            # [m] assumed
  tyre:
    radius: 0.23                  # [m] assumed
    vertical_rate: 124496         # [N/m] table 3.1
    vertical_damping: 0           # [N s/m] assumed
    lateral:                      # the study gives no lateral tyre data (it cites Hopmans 2009, unpublished): all assumed
      model: magic_formula_simple # assumed
      nominal_load: 700           # [N] assumed (about the static corner load, 69.95 kg sprung + 8.5 kg unsprung)
      peak_friction: 1.6          # [-] assumed (FS slick, the docs/vehicle-file.md example)
      friction_load_sensitivity: -0.1   # [-] assumed
      cornering_stiffness: 25.0   # [1/rad] assumed (cornering stiffness / Fz0)
      cornering_stiffness_load_sensitivity: -0.3  # [-] assumed
      shape_factor: 1.4           # [-] assumed (Magic Formula C)
      relaxation_length: 0.25     # [m] assumed
  damper:
    model: dual_rate
    c: 3000                       # [N s/m] straight-line e_d sweep was run at c = 3000; window 3000-4000 (ch. 4)
    e_d: 0.3                      # [-] front e_d chosen by the study (straight line, ch. 3)
    knee: 0.05                    # [m/s] final specification: knee at 50 mm/s
    c_high: 1500                  # [N s/m] final specification: 1500 both ways
rear:
  track: 1.20                     # [m] assumed
  corner_sprung_mass: 69.15       # [kg] table 3.1, rear
  unsprung_mass: 8.75             # [kg] table 3.1, rear
  spring_rate: 61000              # [N/m] table 3.1
  motion_ratio: 2.0               # [-] chapter 2
  anti_roll_stiffness: 46000      # [N m/rad] assumed: ch. 3 (skidpad) finds the rear the more roll-stiff;
                                  # ch. 5.2.1 gives no rear figure ("does not increase very much" without the
                                  # front bar). Rear total 1.08 x the front's (995 vs 927 N m/deg): "more" by the
                                  # least assumption; with the assumed tyres a rear much stiffer than that
                                  # (e.g. the RT12e's ratio, 1.43) slides the car on the skidpad at 1.1 g
  roll_centre_height: 0.03        # [m] assumed
  anti_dive: 0.0                  # [-] assumed: the study gives no geometry; 0 = the springs carry all pitch transfer
  anti_squat: 0.0                 # [-] assumed, as anti_dive
  damper_stroke: 0.050            # [m] assumed
  tyre:
    radius: 0.23                  # [m] assumed
    vertical_rate: 124496         # [N/m] table 3.1
    vertical_damping: 0           # [N s/m] assumed
    lateral:                      # the study gives no lateral tyre data (it cites Hopmans 2009, unpublished): all assumed
      model: magic_formula_simple # assumed
      nominal_load: 700           # [N] assumed (about the static corner load, 69.95 kg sprung + 8.5 kg unsprung)
      peak_friction: 1.6          # [-] assumed (FS slick, the docs/vehicle-file.md example)
      friction_load_sensitivity: -0.1   # [-] assumed
      cornering_stiffness: 25.0   # [1/rad] assumed (cornering stiffness / Fz0)
      cornering_stiffness_load_sensitivity: -0.3  # [-] assumed
      shape_factor: 1.4           # [-] assumed (Magic Formula C)
      relaxation_length: 0.25     # [m] assumed
  damper:
    model: dual_rate
    c: 3000                       # [N s/m] as front
    e_d: 0.2                      # [-] rear e_d chosen by the study (straight line, ch. 3)
    knee: 0.05                    # [m/s] final specification
    c_high: 1500                  # [N s/m] final specification
