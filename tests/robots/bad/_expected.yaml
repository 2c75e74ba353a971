# The catalogue of bad robot files: file -> substrings the one-line error must contain.
# Each message names the field, the offending value and the unit where there is one.
# tests/test_robot_file.py (load_robot -> RobotError) and tests/test_cli_errors.py
# (`cdpr validate FILE` -> exit 2, one line on stderr) both read this index; a file in this
# directory without an entry here (or an entry without a file) fails the tests.

# --- not a robot file at all
not_yaml.yaml: ["robot file", "not_yaml.yaml", "not valid YAML", "line 3"]
tabs_not_yaml.yaml: ["robot file", "not valid YAML", "line 3", "'\\t'"]
not_utf8.yaml: ["robot file", "not_utf8.yaml", "cannot read", "UnicodeDecodeError"]
duplicate_key.yaml: ["robot file", "duplicate key 'mass'", "line 5"]
top_list.yaml: ["robot file", "expected a mapping at the top level", "got list"]
top_scalar.yaml: ["robot file", "expected a mapping at the top level", "got int"]
top_string.yaml: ["robot file", "expected a mapping at the top level", "got str"]
empty.yaml: ["robot file", "empty.yaml", "empty"]
only_comment.yaml: ["robot file", "only_comment.yaml", "empty"]

# --- unknown keys
unknown_top_key.yaml: ["colour: unknown key", "expected one of", "cables"]
unknown_platform_key.yaml: ["platform.volume: unknown key", "inertia, mass"]
unknown_cable_key.yaml: ["cables.1.length: unknown key", "anchor"]
unknown_default_key.yaml: ["defaults.friction: unknown key", "torque_max"]

# --- missing fields
missing_format.yaml: ["format: missing"]
missing_units.yaml: ["units: missing"]
missing_motion.yaml: ["motion: missing"]
missing_platform.yaml: ["platform: missing"]
missing_mass.yaml: ["platform.mass: missing", "[kg]"]
missing_cables.yaml: ["cables: missing"]
empty_cables.yaml: ["cables: expected a non-empty list", "[]"]
missing_anchor.yaml: ["cables.2.anchor: missing", "[m]"]
missing_attachment_rigid.yaml: ["cables.3.attachment: missing", "planar-rigid", "[m]"]
missing_inertia_rigid.yaml: ["platform.inertia: missing", "planar-rigid", "[kg m^2]"]
missing_cable_value.yaml: ["cables.3.torque_max: missing", "defaults.torque_max", "[N m]"]

# --- wrong structure
cables_mapping.yaml: ["cables: expected a non-empty list", "{'anchor': [0, 0]}"]
cable_not_mapping.yaml: ["cables.1: expected a mapping", "[0.0, 0.0]"]
platform_scalar.yaml: ["platform: expected a mapping", "0.08"]
defaults_list.yaml: ["defaults: expected a mapping", "list"]
cable_name_null.yaml: ["cables.1.name: expected a string", "None"]
duplicate_names.yaml: ["cables: cable names must be unique", "'2', '2'"]

# --- wrong vector lengths / shapes
anchor_too_long.yaml: ["cables.2.anchor: expected 2 numbers [m]", "got 3", "[5.0, 0.0, 1.0]"]
anchor_too_short.yaml: ["cables.2.anchor: expected 2 numbers [m]", "got 1", "[5.0]"]
anchor_scalar.yaml: ["cables.2.anchor: expected a list of 2 numbers [m]", "5.0"]
attachment_wrong_length.yaml: ["cables.c.attachment: expected 3 numbers [m]", "got 2", "[-0.1, -0.1]"]
gravity_wrong_length.yaml: ["gravity: expected 2 numbers [m/s^2]", "got 3", "-9.81"]
frame_wrong_length.yaml: ["frame.max: expected 2 numbers [m]", "got 3", "[5, 5, 5]"]
inertia_wrong_shape.yaml: ["platform.inertia: expected 3 principal values or a 3x3 tensor [kg m^2]", "(2,)"]
inertia_ragged.yaml: ["platform.inertia", "[[0.01, 0, 0], [0, 0.01]]", "[kg m^2]"]

# --- non-finite values
anchor_nan.yaml: ["cables.2.anchor[0]: non-finite value nan m"]
mass_inf.yaml: ["platform.mass: non-finite value inf kg"]
tension_max_inf.yaml: ["defaults.tension_max: non-finite value inf N"]
cable_torque_nan.yaml: ["cables.2.torque_max: non-finite value nan N m"]
gravity_neg_inf.yaml: ["gravity[1]: non-finite value -inf m/s^2"]
inertia_nan.yaml: ["platform.inertia: non-finite value nan kg m^2"]
mass_huge_integer.yaml: ["platform.mass: number too large", "401 digits", "[kg]"]

# --- non-numeric values
mass_string.yaml: ["platform.mass: expected a number [kg]", "'heavy'"]
mass_quoted_number.yaml: ["platform.mass: expected a number [kg]", "'0.08'"]
mass_with_unit.yaml: ["platform.mass: expected a number [kg]", "'80 g'"]
mass_null.yaml: ["platform.mass: expected a number [kg]", "None"]
mass_bool.yaml: ["platform.mass: expected a number [kg]", "True"]
drum_radius_bool.yaml: ["defaults.drum_radius: expected a number [m]", "True"]
anchor_string.yaml: ["cables.2.anchor[0]: expected a number [m]", "'five'"]
inertia_string.yaml: ["platform.inertia: expected a number [kg m^2]", "'big'"]

# --- out-of-range values
mass_zero.yaml: ["platform.mass: must be > 0 kg", "got 0 kg"]
mass_negative.yaml: ["platform.mass: must be > 0 kg", "got -0.08 kg"]
drum_radius_zero.yaml: ["cables.1.drum_radius: must be > 0 m", "got 0 m"]
drum_radius_negative_cable.yaml: ["cables.2.drum_radius: must be > 0 m", "got -0.1 m"]
drum_inertia_negative.yaml: ["cables.1.drum_inertia: must be >= 0 kg m^2", "got -0.0005 kg m^2"]
inertia_zero_planar.yaml: ["platform.inertia: must be positive definite", "[[0.]] kg m^2"]
inertia_negative_spatial.yaml: ["platform.inertia: must be positive definite", "-0.01", "kg m^2"]
inertia_nonsymmetric.yaml: ["platform.inertia: tensor must be symmetric", "0.001", "kg m^2"]
inertia_not_positive_definite.yaml: ["platform.inertia: must be positive definite", "0.02", "smallest principal value -0.01 kg m^2"]
inertia_on_point.yaml: ["platform.inertia", "planar-point", "no inertia"]
attachment_on_point.yaml: ["cables.1.attachment", "planar-point", "[0.1, 0.0] m"]
tension_min_negative.yaml: ["cables.1.tension_min: must be >= 0 N", "got -0.1 N"]
tension_min_equals_max.yaml: ["cables.3.tension_max: must exceed tension_min = 0.5 N", "got 0.5 N"]
tension_min_above_max.yaml: ["cables.1.tension_max: must exceed tension_min = 0.6 N", "got 0.5 N"]
torque_max_zero.yaml: ["cables.1.torque_max: must be > 0 N m", "got 0 N m"]
torque_max_negative.yaml: ["cables.4.torque_max: must be > 0 N m", "got -0.3 N m"]
frame_inverted.yaml: ["frame.max: must be >= frame.min", "[5., 5.] m", "[0., 0.] m"]

# --- geometry
coincident_anchors.yaml: ["cables.4.anchor: coincides with cables.3.anchor", "[5., 5.] m"]
coincident_rigid.yaml: ["cables.4: anchor and attachment both coincide with cables.3", "[5., 5.] m", "[0.1, 0.1] m"]
too_few_cables_planar.yaml: ["cables: 1 cables", "planar-point", "2 degrees of freedom"]
too_few_cables_spatial_rigid.yaml: ["cables: 5 cables", "spatial-rigid", "6 degrees of freedom"]

# --- format, units, motion type
format_version.yaml: ["format: unsupported format 'cdpr-robot/2'", "'cdpr-robot/1'"]
format_number.yaml: ["format: unsupported format 1", "'cdpr-robot/1'"]
units_mm.yaml: ["units: only 'SI' is supported", "'mm'"]
motion_unknown.yaml: ["motion: unknown motion type '6DOF'", "planar-point (2T)", "spatial-rigid (3R3T)"]
motion_number.yaml: ["motion: unknown motion type 2", "expected one of"]

# --- more wrong types
inertia_bool.yaml: ["platform.inertia: expected a number [kg m^2]", "True"]
inertia_mapping.yaml: ["platform.inertia: expected a number [kg m^2]", "{'xx': 1}"]
inertia_3x2.yaml: ["platform.inertia: expected 3 principal values or a 3x3 tensor [kg m^2]", "(3, 2)"]
frame_list.yaml: ["frame: expected a mapping", "[0, 5]"]
gravity_string.yaml: ["gravity: expected a list of 2 numbers [m/s^2]", "'down'"]
motion_list.yaml: ["motion: unknown motion type ['2T']"]
# the safe loader never builds Python objects
python_tag.yaml: ["robot file", "YAML tags (!!python/name:os.system) are not accepted", "line 4"]

# --- motor speed limits (optional; omitted means none)
speed_max_negative.yaml: ["cables.2.speed_max: must be > 0 rad/s", "-5 rad/s"]
speed_max_zero.yaml: ["cables.2.speed_max: must be > 0 rad/s", "got 0 rad/s"]
speed_max_string.yaml: ["cables.2.speed_max: expected a number [rad/s]", "'fast'"]
speed_max_default_inf.yaml: ["defaults.speed_max: non-finite value inf rad/s", "leave the key out for no limit"]

# --- YAML 1.1 number forms: only plain decimal and exponent forms are numbers
mass_sexagesimal.yaml: ["robot file", "number '1:20'", "line 4", "only plain decimal and exponent forms are accepted"]
mass_sexagesimal_float.yaml: ["number '1:20.5'", "line 4", "only plain decimal and exponent forms"]
mass_hex.yaml: ["number '0x10'", "line 4", "only plain decimal and exponent forms"]
mass_binary.yaml: ["number '0b101'", "line 4", "only plain decimal and exponent forms"]
mass_octal.yaml: ["number '010'", "line 4", "only plain decimal and exponent forms"]
mass_underscore.yaml: ["number '1_000'", "line 4", "only plain decimal and exponent forms"]
mass_underscore_float.yaml: ["number '1_000.5'", "line 4", "only plain decimal and exponent forms"]
mass_bad_date.yaml: ["robot file", "not valid YAML", "ValueError", "month must be in 1..12"]

# --- YAML features a robot file may not use: tags, anchors and aliases, deep nesting
tag_int_string.yaml: ["robot file", "YAML tags (!!int) are not accepted", "line 4, column 18"]
tag_int_fraction.yaml: ["YAML tags (!!int) are not accepted", "line 4"]
tag_int_empty.yaml: ["YAML tags (!!int) are not accepted", "line 4"]
tag_int_0x.yaml: ["YAML tags (!!int) are not accepted", "line 4"]
tag_float_abc.yaml: ["YAML tags (!!float) are not accepted", "line 4"]
tag_map_on_scalar.yaml: ["YAML tags (!!map) are not accepted", "line 4"]
deep_nesting.yaml: ["robot file", "nested more than 32 levels deep", "line 4"]
alias_bomb.yaml: ["robot file", "YAML anchors and aliases (&a0, *a0) are not accepted", "line 6", "write the values out"]
anchor_only.yaml: ["YAML anchors and aliases (&p, *p) are not accepted", "line 4"]
alias_defaults.yaml: ["YAML anchors and aliases (&d, *d) are not accepted", "line 5"]

# --- values shown in a message are cut to a readable length; names are one printable line
inertia_long_value.yaml: ["platform.inertia: expected a number [kg m^2]", "{'values': [1.0, 1.0,", "...]}"]
cables_long_value.yaml: ["cables: expected a non-empty list of cables", "...}"]
cable_name_newline.yaml: ["cables.2.name: expected 1 to 64 printable characters", "'a\\nb'"]
cable_name_surrogate.yaml: ["cables.2.name: expected 1 to 64 printable characters", "'\\ud800'"]
cable_name_long.yaml: ["cables.2.name: expected 1 to 64 printable characters", "xxx..."]
too_many_cables.yaml: ["cables: 101 cables, more than the 100 a robot may have"]
unknown_key_huge.yaml: ["robot file", "not valid YAML", "line 4"]
