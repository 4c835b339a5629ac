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
steering_ratio: 4.5               # [-] assumed
front:
  track: 1.20                     # [m] assumed
  corner_sprung_mass: 69.95       # [kg] table 3.1, front
  unsprung_mass: 8.5              # [kg] table 3.1, front
  spring_rate: 61000              # [N/m] table 3.1, at the damper
  motion_ratio: 2.0               # [-] chapter 2: wheel travel twice the damper travel
  anti_roll_stiffness: 0          # [N m/rad] assumed (bar not modelled in the quarter car)
  roll_centre_height: 0.03        # [m] assumed
  damper_stroke: 0.050            # [m] assumed
  tyre:
    radius: 0.23                  # [m] assumed
    vertical_rate: 124496         # [N/m] table 3.1
    vertical_damping: 0           # [N s/m] assumed
    lateral:                      # handling keys (issue 5); the study gives no tyre data: all assumed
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
  anti_roll_stiffness: 0          # [N m/rad] assumed
  roll_centre_height: 0.03        # [m] assumed
  damper_stroke: 0.050            # [m] assumed
  tyre:
    radius: 0.23                  # [m] assumed
    vertical_rate: 124496         # [N/m] table 3.1
    vertical_damping: 0           # [N s/m] assumed
    lateral:                      # handling keys (issue 5); the study gives no tyre data: all assumed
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
