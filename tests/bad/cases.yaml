# The broken-input corpus: every case must end in a clean refusal.
#
# Each case:
#   id:      a name for the test
#   args:    wheelsim's arguments. {bad} is tests/bad, {robots} is robots/, {tmp} a fresh
#            empty directory, {out} is {tmp}/out (which must hold nothing afterwards).
#   code:    the exit code: 1 for a bad file or value, 2 for a usage error (typer's).
#   expect:  substrings of the one "wheelsim: error:" line (code 1) or of stderr (code 2):
#            the file or option, the field path and, where known, FILE:LINE.
#   make:    big (a 30 MB {tmp}/big.yaml), file ({tmp}/file, a regular file whose content
#            must be unchanged afterwards), fifo ({tmp}/fifo, a named pipe nobody writes).
#   subprocess: true -> through the installed script rather than main() in-process.
#   xfail:   a known gap, with the reason (strict: remove the mark once it passes).

# ---- robot files: reading ----------------------------------------------------------------
- {id: empty, args: [info, "{bad}/robots/empty.yaml"], code: 1, expect: ["empty.yaml", "empty"], subprocess: true}
- {id: comments-only, args: [info, "{bad}/robots/comments_only.yaml"], code: 1, expect: ["comments_only.yaml", "no YAML document"]}
- {id: binary-garbage, args: [info, "{bad}/robots/garbage.bin"], code: 1, expect: ["garbage.bin", "binary"], subprocess: true}
- {id: not-utf8, args: [matrix, "{bad}/robots/latin1.yaml"], code: 1, expect: ["latin1.yaml", "UTF-8"]}
- {id: robot-missing, args: [info, "{bad}/robots/no_such_robot.yaml"], code: 1, expect: ["no_such_robot.yaml", "not found"]}
- {id: robot-path-empty, args: [info, ""], code: 1, expect: ["''", "empty"]}
- {id: robot-is-directory, args: [matrix, "{bad}/robots"], code: 1, expect: ["robots", "directory"]}
- {id: robot-under-a-file, args: [info, "{bad}/robots/empty.yaml/robot.yaml"], code: 1, expect: ["empty.yaml/robot.yaml"]}
- {id: tens-of-megabytes, args: [info, "{tmp}/big.yaml"], code: 1, expect: ["big.yaml", "larger than"], make: big}

# ---- robot files: YAML syntax and structure ----------------------------------------------
- {id: syntax-unclosed-flow, args: [info, "{bad}/robots/syntax_unclosed.yaml"], code: 1, expect: ["syntax_unclosed.yaml:4:", "YAML syntax error"]}
- {id: syntax-indentation, args: [info, "{bad}/robots/syntax_indent.yaml"], code: 1, expect: ["syntax_indent.yaml:5:", "YAML syntax error"]}
- {id: tabs, args: [info, "{bad}/robots/tabs.yaml"], code: 1, expect: ["tabs.yaml:3:", "tab"], subprocess: true}
- {id: top-level-list, args: [info, "{bad}/robots/top_list.yaml"], code: 1, expect: ["top_list.yaml:1:", "mapping", "list"]}
- {id: top-level-scalar, args: [info, "{bad}/robots/top_scalar.yaml"], code: 1, expect: ["top_scalar.yaml:1:", "mapping", "string"]}
- {id: two-documents, args: [info, "{bad}/robots/two_documents.yaml"], code: 1, expect: ["two_documents.yaml:4:", "document"]}
- {id: duplicate-key-top, args: [info, "{bad}/robots/duplicate_key_top.yaml"], code: 1, expect: ["duplicate_key_top.yaml:4: name:", "duplicate key"]}
- {id: duplicate-key-wheel, args: [info, "{bad}/robots/duplicate_key_wheel.yaml"], code: 1, expect: ["duplicate_key_wheel.yaml:5: wheels[2].dx:", "duplicate key"]}
- {id: complex-key, args: [info, "{bad}/robots/complex_key.yaml"], code: 1, expect: ["complex_key.yaml:2:", "plain name"]}
- {id: null-key, args: [info, "{bad}/robots/null_key.yaml"], code: 1, expect: ["null_key.yaml:3: wheels[0]:", "plain name"]}
- {id: undefined-alias, args: [info, "{bad}/robots/undefined_alias.yaml"], code: 1, expect: ["undefined_alias.yaml:3:", "alias"]}

# ---- robot files: hostile YAML -------------------------------------------------------------
- {id: alias-bomb, args: [info, "{bad}/robots/alias_bomb.yaml"], code: 1, expect: ["alias_bomb.yaml", "values"], subprocess: true}
- {id: merge-key-bomb, args: [info, "{bad}/robots/merge_bomb.yaml"], code: 1, expect: ["merge_bomb.yaml", "values"]}
- {id: merge-key-self, args: [info, "{bad}/robots/merge_self.yaml"], code: 1, expect: ["merge_self.yaml:3:", "merge"]}
- {id: merge-key-scalar, args: [info, "{bad}/robots/merge_scalar.yaml"], code: 1, expect: ["merge_scalar.yaml:3:", "merge"]}
- {id: deep-flow-nesting, args: [info, "{bad}/robots/deep_flow.yaml"], code: 1, expect: ["deep_flow.yaml:2:", "nested too deeply"]}
- {id: deep-block-nesting, args: [info, "{bad}/robots/deep_block.yaml"], code: 1, expect: ["deep_block.yaml:66:", "nested too deeply"]}
- {id: python-object-tag, args: [info, "{bad}/robots/python_object.yaml"], code: 1, expect: ["python_object.yaml:1: name:", "python/object", "not allowed"], subprocess: true}
- {id: python-name-tag, args: [matrix, "{bad}/robots/python_name.yaml"], code: 1, expect: ["python_name.yaml:3: wheels[0].a:", "not allowed"]}
- {id: custom-tag, args: [info, "{bad}/robots/custom_tag.yaml"], code: 1, expect: ["custom_tag.yaml:3: wheels[0]:", "!wheel"]}
- {id: timestamp-value, args: [info, "{bad}/robots/timestamp_value.yaml"], code: 1, expect: ["timestamp_value.yaml:5: wheels[2].theta:", "timestamp"]}

# ---- robot files: types and values ---------------------------------------------------------
- {id: name-not-string, args: [info, "{bad}/robots/name_number.yaml"], code: 1, expect: ["name_number.yaml:1: name:", "string"]}
- {id: wheels-mapping, args: [info, "{bad}/robots/wheels_mapping.yaml"], code: 1, expect: ["wheels_mapping.yaml:2: wheels:", "list"]}
- {id: wheels-empty, args: [info, "{bad}/robots/wheels_empty.yaml"], code: 1, expect: ["wheels_empty.yaml:2: wheels:", "at least one wheel"]}
- {id: wheel-scalar, args: [info, "{bad}/robots/wheel_scalar.yaml"], code: 1, expect: ["wheel_scalar.yaml:4: wheels[1]:", "mapping"]}
- {id: too-many-wheels, args: [info, "{bad}/robots/too_many_wheels.yaml"], code: 1, expect: ["too_many_wheels.yaml:2: wheels:", "64"]}
- {id: string-for-number, args: [info, "{bad}/robots/a_string.yaml"], code: 1, expect: ["a_string.yaml:5: wheels[2].a:", "string", "without quotes"]}
- {id: number-with-units, args: [matrix, "{bad}/robots/a_units.yaml"], code: 1, expect: ["a_units.yaml:5: wheels[2].a:", "'5 cm'"]}
- {id: boolean-for-number, args: [info, "{bad}/robots/dx_bool.yaml"], code: 1, expect: ["dx_bool.yaml:5: wheels[2].dx:", "boolean"]}
- {id: list-for-number, args: [info, "{bad}/robots/phi_list.yaml"], code: 1, expect: ["phi_list.yaml:5: wheels[2].phi:", "list"]}
- {id: null-for-number, args: [info, "{bad}/robots/a_null.yaml"], code: 1, expect: ["a_null.yaml:5: wheels[2].a:", "null"]}
- {id: description-number, args: [info, "{bad}/robots/description_number.yaml"], code: 1, expect: ["description_number.yaml:2: description:", "string"]}
- {id: nan, args: [info, "{bad}/robots/a_nan.yaml"], code: 1, expect: ["a_nan.yaml:5: wheels[2].a:", "finite"]}
- {id: minus-infinity, args: [matrix, "{bad}/robots/dy_inf.yaml"], code: 1, expect: ["dy_inf.yaml:5: wheels[2].dy:", "finite"]}
- {id: overflow-1e999, args: [info, "{bad}/robots/a_overflow.yaml"], code: 1, expect: ["a_overflow.yaml:5: wheels[2].a:", "finite"]}
- {id: integer-5000-digits, args: [info, "{bad}/robots/theta_5000_digits.yaml"], code: 1, expect: ["theta_5000_digits.yaml:5: wheels[2].theta:", "5000 characters"]}
- {id: integer-too-large-for-float, args: [info, "{bad}/robots/theta_huge_int.yaml"], code: 1, expect: ["theta_huge_int.yaml:5: wheels[2].theta:", "too large"]}
- {id: radius-zero, args: [info, "{bad}/robots/a_zero.yaml"], code: 1, expect: ["a_zero.yaml:5: wheels[2].a:", "greater than 0"]}
- {id: radius-negative, args: [matrix, "{bad}/robots/a_negative.yaml"], code: 1, expect: ["a_negative.yaml:5: wheels[2].a:", "greater than 0"]}
- {id: radius-denormal, args: [info, "{bad}/robots/a_tiny.yaml"], code: 1, expect: ["a_tiny.yaml:5: wheels[2].a:", "at least"]}
- {id: position-1e300, args: [info, "{bad}/robots/dx_far.yaml"], code: 1, expect: ["dx_far.yaml:5: wheels[2].dx:", "at least"]}
- {id: body-negative, args: [info, "{bad}/robots/body_negative.yaml"], code: 1, expect: ["body_negative.yaml:2: body.length:", "greater than 0"]}
- {id: phi-90-deg, args: [info, "{bad}/robots/phi_90.yaml"], code: 1, expect: ["phi_90.yaml:5: wheels[2].phi:", "90"], subprocess: true}
- {id: phi-minus-90-deg, args: [matrix, "{bad}/robots/phi_minus_90.yaml"], code: 1, expect: ["phi_minus_90.yaml:5: wheels[2].phi:", "-90"]}
- {id: phi-half-pi-rad, args: [info, "{bad}/robots/phi_rad_half_pi.yaml"], code: 1, expect: ["phi_rad_half_pi.yaml:5: wheels[1].phi:", "pi/2"]}
- {id: phi-degrees-in-rad-file, args: [info, "{bad}/robots/phi_rad_written_in_degrees.yaml"], code: 1, expect: ["phi_rad_written_in_degrees.yaml:4: wheels[0].phi:", "rad"]}
- {id: angle-unit-unknown, args: [info, "{bad}/robots/angle_unit_grad.yaml"], code: 1, expect: ["angle_unit_grad.yaml:2: angle_unit:", "'grad'", "'deg'"]}
- {id: wheel-type-unknown, args: [info, "{bad}/robots/type_mecanum.yaml"], code: 1, expect: ["type_mecanum.yaml:5: wheels[2].type:", "'mecanum'", "'roller'"]}
- {id: fixed-wheel-with-phi, args: [info, "{bad}/robots/fixed_with_phi.yaml"], code: 1, expect: ["fixed_with_phi.yaml:5: wheels[2].phi:", "no rollers"]}
- {id: castor-without-offset, args: [info, "{bad}/robots/castor_without_d.yaml"], code: 1, expect: ["castor_without_d.yaml:5: wheels[2].d:", "offset"]}
- {id: duplicate-wheel-names, args: [info, "{bad}/robots/duplicate_wheel_names.yaml"], code: 1, expect: ["duplicate_wheel_names.yaml:5: wheels[2].name:", "'w0'", "twice"]}
- {id: missing-wheels, args: [info, "{bad}/robots/missing_wheels.yaml"], code: 1, expect: ["missing_wheels.yaml:1: wheels:", "missing"]}
- {id: missing-radius, args: [info, "{bad}/robots/missing_a.yaml"], code: 1, expect: ["missing_a.yaml:5: wheels[2].a:", "missing", "radius"]}
- {id: unknown-key-synonym, args: [info, "{bad}/robots/unknown_key_radius.yaml"], code: 1, expect: ["unknown_key_radius.yaml:5: wheels[2].radius:", "unknown key", "did you mean 'a'?"]}
- {id: unknown-key-typo, args: [matrix, "{bad}/robots/unknown_key_typo.yaml"], code: 1, expect: ["unknown_key_typo.yaml:5: wheels[2].thetta:", "did you mean 'theta'?"], subprocess: true}
- {id: unknown-key-top, args: [info, "{bad}/robots/unknown_key_top.yaml"], code: 1, expect: ["unknown_key_top.yaml:2: angle_units:", "did you mean 'angle_unit'?"]}
- {id: key-at-wrong-level, args: [info, "{bad}/robots/key_at_wrong_level.yaml"], code: 1, expect: ["key_at_wrong_level.yaml:5: wheels[2].angle_unit:", "top level"]}
- {id: name-with-slash, args: [info, "{bad}/robots/name_slash.yaml"], code: 1, expect: ["name_slash.yaml:1: name:", "'robots/evil'", "plain name"]}
- {id: name-dotdot, args: [matrix, "{bad}/robots/name_dotdot.yaml"], code: 1, expect: ["name_dotdot.yaml:1: name:", "'..'", "plain name"]}
- {id: wheel-name-with-space, args: [info, "{bad}/robots/wheel_name_space.yaml"], code: 1, expect: ["wheel_name_space.yaml:5: wheels[2].name:", "'rear right'"]}
- {id: bad-robot-through-inverse, args: [inverse, "{bad}/robots/phi_90.yaml", --twist, "0,0,0"], code: 1, expect: ["phi_90.yaml:5: wheels[2].phi:"]}
- {id: bad-robot-through-run, args: [run, "{bad}/robots/phi_rad_half_pi.yaml", --omega, "1,1", --out, "{out}"], code: 1, expect: ["phi_rad_half_pi.yaml:5: wheels[1].phi:"]}
- {id: robot-directory-through-run, args: [run, "{bad}", --omega, "1", --out, "{out}"], code: 1, expect: ["directory"]}

# ---- options of matrix / inverse / info ----------------------------------------------------
- {id: twist-count, args: [inverse, "{robots}/mecanum.yaml", --twist, "1,2"], code: 1, expect: ["--twist", "expected 3"]}
- {id: twist-not-number, args: [inverse, "{robots}/mecanum.yaml", --twist, "0.1,fast,0"], code: 1, expect: ["--twist", "'fast'", "not a number"], subprocess: true}
- {id: twist-empty, args: [inverse, "{robots}/mecanum.yaml", --twist, ""], code: 1, expect: ["--twist", "not a number"]}
- {id: twist-infinite, args: [inverse, "{robots}/mecanum.yaml", --twist, "1e999,0,0"], code: 1, expect: ["--twist", "not finite"]}
- {id: twist-nan, args: [inverse, "{robots}/mecanum.yaml", --twist, "nan,0,0"], code: 1, expect: ["--twist", "not finite"]}
- {id: twist-impossible, args: [inverse, "{robots}/differential.yaml", --twist, "0,0.3,0"], code: 1, expect: ["'differential'", "lateral v", "--twist"]}
- {id: twist-huge-impossible, args: [inverse, "{robots}/differential.yaml", --twist, "1e300,1e300,1e300"], code: 1, expect: ["'differential'", "lateral v"]}
- {id: twist-overflows-wheel-speeds, args: [inverse, "{robots}/mecanum.yaml", --twist, "1e308,0,0", --json], code: 1, expect: ["'mecanum'", "too large"]}
- {id: twist-missing, args: [inverse, "{robots}/mecanum.yaml"], code: 2, expect: ["--twist"]}
- {id: matrix-format-unknown, args: [matrix, "{robots}/mecanum.yaml", --format, xml], code: 1, expect: ["--format", "'xml'"]}
- {id: matrix-which-unknown, args: [matrix, "{robots}/mecanum.yaml", --format, csv, --which, Q], code: 1, expect: ["--which", "'Q'"]}
- {id: robot-argument-missing, args: [info], code: 2, expect: ["ROBOT"]}
- {id: unknown-option, args: [info, "{robots}/mecanum.yaml", --verbose-please], code: 2, expect: ["--verbose-please"], subprocess: true}
- {id: unknown-command, args: [simulate, "{robots}/mecanum.yaml"], code: 2, expect: ["simulate"]}

# ---- run: wheel-speed options --------------------------------------------------------------
- {id: omega-count, args: [run, "{robots}/mecanum.yaml", --omega, "1.5,-1.5,1.5", --out, "{out}"], code: 1, expect: ["--omega", "4"], subprocess: true}
- {id: omega-not-number, args: [run, "{robots}/mecanum.yaml", --omega, "1.5,x,1.5,-1.5", --out, "{out}"], code: 1, expect: ["--omega", "'x'"]}
- {id: every-zero, args: [run, "{robots}/mecanum.yaml", --omega, "1.5,-1.5,1.5,-1.5", --every, "0", --out, "{out}"], code: 1, expect: ["--every", "at least 1"]}
- {id: omega-nan, args: [run, "{robots}/mecanum.yaml", --omega, "nan,1,1,1", --out, "{out}"], code: 1, expect: ["--omega", "finite"]}
- {id: omega-empty, args: [run, "{robots}/mecanum.yaml", --omega, "", --out, "{out}"], code: 1, expect: ["--omega"]}
- {id: omega-overflows-pose, args: [run, "{bad}/valid/no_limits_mecanum.yaml", --omega, "1e308,1e308,-1e308,1e308", --out, "{out}"], code: 1, expect: ["--omega"]}
- {id: run-twist-count, args: [run, "{robots}/mecanum.yaml", --twist, "0.1,0", --out, "{out}"], code: 1, expect: ["--twist", "3"]}
- {id: run-twist-impossible, args: [run, "{robots}/differential.yaml", --twist, "0,0.3,0", --out, "{out}"], code: 1, expect: ["--twist", "lateral v"]}
- {id: initial-count, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --initial, "1,2", --out, "{out}"], code: 1, expect: ["--initial", "3"]}
- {id: initial-not-number, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --initial, "0,0,north", --out, "{out}"], code: 1, expect: ["--initial", "'north'"]}

# ---- run: time grid ------------------------------------------------------------------------
- {id: dt-zero, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --dt, "0", --out, "{out}"], code: 1, expect: ["--dt"], subprocess: true}
- {id: dt-negative, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --dt, "-0.1", --out, "{out}"], code: 1, expect: ["--dt"]}
- {id: dt-nan, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --dt, "nan", --out, "{out}"], code: 1, expect: ["--dt"]}
- {id: dt-not-number, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --dt, "fast", --out, "{out}"], code: 2, expect: ["--dt"]}
- {id: duration-zero, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --duration, "0", --out, "{out}"], code: 1, expect: ["--duration"]}
- {id: duration-negative, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --duration, "-5", --out, "{out}"], code: 1, expect: ["--duration"]}
- {id: duration-infinite, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --duration, "inf", --out, "{out}"], code: 1, expect: ["--duration"]}
- {id: duration-off-grid, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --duration, "1.05", --dt, "0.1", --out, "{out}"], code: 1, expect: ["--duration", "whole number of steps"]}
- {id: steps-too-many, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --duration, "1e6", --dt, "1e-6", --out, "{out}"], code: 1, expect: ["1,000,000,000,000 steps"], subprocess: true}
- {id: steps-overflow, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --duration, "1e308", --dt, "1e-308", --out, "{out}"], code: 1, expect: ["--dt", "overflow"]}

# ---- run: schedule files -------------------------------------------------------------------
- {id: schedule-missing, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/no_such.yaml", --out, "{out}"], code: 1, expect: ["no_such.yaml", "not found"]}
- {id: schedule-directory, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules", --out, "{out}"], code: 1, expect: ["schedules", "directory"]}
- {id: schedule-empty, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/empty.yaml", --out, "{out}"], code: 1, expect: ["empty.yaml", "empty"]}
- {id: schedule-negative-duration, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/negative_duration.yaml", --out, "{out}"], code: 1, expect: ["negative_duration.yaml:3: segments[1].duration:", "positive"], subprocess: true}
- {id: schedule-zero-duration, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/zero_duration.yaml", --out, "{out}"], code: 1, expect: ["zero_duration.yaml:1: segments[0].duration:"]}
- {id: schedule-duration-string, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/duration_string.yaml", --out, "{out}"], code: 1, expect: ["duration_string.yaml:1: segments[0].duration:", "'2 s'"]}
- {id: schedule-off-grid, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/off_grid.yaml", --dt, "0.1", --out, "{out}"], code: 1, expect: ["off_grid.yaml:2: segments[1].duration:", "whole number of steps"]}
- {id: schedule-omega-count, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/omega_count.yaml", --out, "{out}"], code: 1, expect: ["omega_count.yaml:2: segments[1].omega:", "4"]}
- {id: schedule-omega-not-number, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/omega_not_number.yaml", --out, "{out}"], code: 1, expect: ["omega_not_number.yaml:1: segments[0].omega[1]:", "'fast'"]}
- {id: schedule-omega-and-twist, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/both_omega_twist.yaml", --out, "{out}"], code: 1, expect: ["both_omega_twist.yaml:1: segments[0]:", "not both"]}
- {id: schedule-unknown-key, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/unknown_key.yaml", --out, "{out}"], code: 1, expect: ["unknown_key.yaml:2: segments[1].time:", "did you mean 'duration'?"]}
- {id: schedule-not-a-list, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/not_a_list.yaml", --out, "{out}"], code: 1, expect: ["not_a_list.yaml:1:", "duration"]}
- {id: schedule-alias-bomb, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/alias_bomb.yaml", --out, "{out}"], code: 1, expect: ["alias_bomb.yaml", "values"]}
- {id: schedule-python-tag, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/python_tag.yaml", --out, "{out}"], code: 1, expect: ["python_tag.yaml:1:", "not allowed"]}
- {id: schedule-twist-impossible, args: [run, "{robots}/differential.yaml", --schedule, "{bad}/schedules/twist_infeasible.yaml", --out, "{out}"], code: 1, expect: ["twist_infeasible.yaml:3: segments[1]", "lateral v"]}
- {id: csv-times-backwards, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/backwards.csv", --out, "{out}"], code: 1, expect: ["backwards.csv:4: t:", "increas"], subprocess: true}
- {id: csv-time-repeated, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/repeated_time.csv", --out, "{out}"], code: 1, expect: ["repeated_time.csv:4: t:", "increas"]}
- {id: csv-negative-time, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/negative_time.csv", --out, "{out}"], code: 1, expect: ["negative_time.csv:2: t:"]}
- {id: csv-unknown-wheel, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/unknown_wheel.csv", --out, "{out}"], code: 1, expect: ["unknown_wheel.csv:1:", "front_rigth"]}
- {id: csv-missing-wheel, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/missing_wheel.csv", --out, "{out}"], code: 1, expect: ["missing_wheel.csv:1:", "front_right"]}
- {id: csv-not-number, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/not_number.csv", --out, "{out}"], code: 1, expect: ["not_number.csv:3: rear_left:", "'x'"]}
- {id: csv-nan, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/nan.csv", --out, "{out}"], code: 1, expect: ["nan.csv:3: rear_left:", "finite"]}
- {id: csv-ragged-row, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/ragged.csv", --out, "{out}"], code: 1, expect: ["ragged.csv:3:", "columns"]}
- {id: csv-no-time-column, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/no_time_column.csv", --out, "{out}"], code: 1, expect: ["no_time_column.csv:1: t:"]}
- {id: csv-one-row, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/one_row.csv", --out, "{out}"], code: 1, expect: ["one_row.csv:2:", "two rows"]}

# ---- run: outputs --------------------------------------------------------------------------
- {id: out-is-a-file, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --out, "{tmp}/file"], code: 1, expect: ["file", "not a directory"], make: file, subprocess: true}
- {id: out-under-a-file, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --out, "{tmp}/file/out"], code: 1, expect: ["file/out"], make: file}
- {id: out-in-proc, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --out, "/proc/wheelsim-out"], code: 1, expect: ["/proc/wheelsim-out"]}
- {id: csv-is-a-directory, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --csv, "{tmp}"], code: 1, expect: ["directory"]}
- {id: csv-under-a-file, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --csv, "{tmp}/file/run.csv"], code: 1, expect: ["file", "not a directory"], make: file}

# ---- issue 10: numbers YAML 1.1 reads differently, overflows, clashes, non-regular files -----
- {id: yaml11-octal-phi, args: [info, "{bad}/robots/phi_octal.yaml"], code: 1, expect: ["phi_octal.yaml:5: wheels[2].phi:", "octal (37)", "did you mean 45?"]}
- {id: yaml11-octal-010, args: [matrix, "{bad}/robots/theta_octal.yaml"], code: 1, expect: ["theta_octal.yaml:5: wheels[2].theta:", "octal (8)", "did you mean 10?"]}
- {id: yaml11-sexagesimal, args: [info, "{bad}/robots/theta_sexagesimal.yaml"], code: 1, expect: ["theta_sexagesimal.yaml:5: wheels[2].theta:", "base-60", "(90)"]}
- {id: yaml11-binary, args: [info, "{bad}/robots/phi_binary.yaml"], code: 1, expect: ["phi_binary.yaml:5: wheels[2].phi:", "binary", "(3)"]}
- {id: yaml11-octal-duration, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/duration_octal.yaml", --out, "{out}"], code: 1, expect: ["duration_octal.yaml:1: [0].duration:", "octal (8)", "did you mean 10?"]}
- {id: schedule-integer-400-digits, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/omega_400_digits.yaml", --out, "{out}"], code: 1, expect: ["omega_400_digits.yaml:2: [1].omega[3]:", "too large"], subprocess: true}
- {id: skid-icr-span-1e-300, args: [info, "{bad}/robots/skid_span_tiny.yaml"], code: 1, expect: ["skid_span_tiny.yaml:2: skid.y_left:", "1e-300", "apart"]}
- {id: skid-icr-span-denormal, args: [run, "{bad}/robots/skid_span_denormal.yaml", --omega, "1,1,1,1", --out, "{out}"], code: 1, expect: ["skid_span_denormal.yaml:2: skid.y_left:", "5e-324"], subprocess: true}
- {id: wheel-name-is-a-steer-column, args: [info, "{bad}/robots/steer_name_clash.yaml"], code: 1, expect: ["steer_name_clash.yaml:4: wheels[1].name:", "'steer_fl'", "'fl'"]}
- {id: schedule-empty-says-schedule, args: [run, "{robots}/mecanum.yaml", --schedule, "{bad}/schedules/empty.yaml", --out, "{out}"], code: 1, expect: ["empty.yaml", "a schedule is a list of segments"]}
- {id: robot-is-a-fifo, args: [info, "{tmp}/fifo"], code: 1, expect: ["fifo", "not a regular file"], make: fifo, subprocess: true}
- {id: schedule-is-a-fifo, args: [run, "{robots}/mecanum.yaml", --schedule, "{tmp}/fifo", --out, "{out}"], code: 1, expect: ["fifo", "not a regular file"], make: fifo}
# every other file wheelsim reads goes through the same reader (model/textfile.py): a FIFO there hung too
- {id: plot-csv-is-a-fifo, args: [plot, "{tmp}/fifo", -r, "{robots}/mecanum.yaml", --png, "{out}/p.png"], code: 1, expect: ["fifo", "not a regular file", "trajectory CSV"], make: fifo, subprocess: true}
- {id: animate-csv-is-a-fifo, args: [animate, "{tmp}/fifo", -r, "{robots}/mecanum.yaml", --gif, "{out}/a.gif"], code: 1, expect: ["fifo", "not a regular file"], make: fifo, subprocess: true}
- {id: follow-path-csv-is-a-fifo, args: [follow, "{robots}/differential.yaml", --path, "{tmp}/fifo", --out, "{out}"], code: 1, expect: ["fifo", "not a regular file", "path file"], make: fifo, subprocess: true}
- {id: odometry-log-is-a-fifo, args: [odometry, "{robots}/differential.yaml", --log, "{tmp}/fifo", --out, "{out}"], code: 1, expect: ["fifo", "not a regular file", "encoder log"], make: fifo, subprocess: true}
- {id: calibrate-log-is-a-fifo, args: [calibrate, "{robots}/differential.yaml", --log, "{tmp}/fifo"], code: 1, expect: ["fifo", "not a regular file"], make: fifo, subprocess: true}
- {id: import-urdf-is-a-fifo, args: [import, "{tmp}/fifo", --out, "{out}/r.yaml"], code: 1, expect: ["fifo", "not a regular file", "URDF"], make: fifo, subprocess: true}
- {id: omega-overflows-heading, args: [run, "{bad}/valid/no_limits_mecanum.yaml", --omega, "1e308,1,1,1", --out, "{out}"], code: 1, expect: ["--omega", "overflow"]}

# ---- seeds and extreme robots (probe of 06:45, section 4) --------------------------------
- {id: drift-seed-negative, args: [drift, "{robots}/differential.yaml", --errors, "{robots}/../errors/differential_radius.yaml", --omega, "1,1", --runs, "50", --seed, "-5", --out, "{out}"], code: 1, expect: ["seed", "-5 is outside 0..9223372036854775807"]}
- {id: drift-seed-huge, args: [drift, "{robots}/differential.yaml", --errors, "{robots}/../errors/differential_radius.yaml", --omega, "1,1", --runs, "50", --seed, "99999999999999999999999999", --out, "{out}"], code: 1, expect: ["seed", "is outside 0..9223372036854775807"]}
- {id: umbmark-seed-negative, args: [umbmark, "{robots}/differential.yaml", --errors, "{robots}/../errors/differential_radius.yaml", --seed, "-1"], code: 1, expect: ["seed", "-1 is outside 0..9223372036854775807"]}
- {id: umbmark-seed-2-to-63, args: [umbmark, "{robots}/differential.yaml", --errors, "{robots}/../errors/differential_radius.yaml", --seed, "9223372036854775808"], code: 1, expect: ["seed", "is outside"]}
- {id: umbmark-steered-robot, args: [umbmark, "{robots}/swerve.yaml", --errors, "{bad}/valid/seed_only_errors.yaml"], code: 1, expect: ["robot 'swerve' has steered wheels", "UMBmark"]}
- {id: umbmark-side-huge, args: [umbmark, "{robots}/differential.yaml", --errors, "{robots}/../errors/differential_radius.yaml", --side, "1e9"], code: 1, expect: ["--side:", "at most 5,000,000"]}
- {id: umbmark-dt-tiny, args: [umbmark, "{robots}/differential.yaml", --errors, "{robots}/../errors/differential_radius.yaml", --dt, "1e-300"], code: 1, expect: ["--dt:", "5.26e+301 steps"]}
- {id: run-duration-huge, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --duration, "1e300", --out, "{out}"], code: 1, expect: ["--duration:", "1e+301 steps"]}
- {id: run-dt-tiny, args: [run, "{robots}/mecanum.yaml", --omega, "1,1,1,1", --dt, "1e-300", --out, "{out}"], code: 1, expect: ["--dt:", "1e+301 steps"]}

# ---- messages that broke the one-clear-line promise (probe section 8) ----------------------
- {id: control-character, args: [info, "{bad}/robots/control_character.yaml"], code: 1, expect: ["control_character.yaml:2:", "character U+001B is not allowed in YAML"]}
- {id: lone-surrogate-name, args: [info, "{bad}/robots/name_surrogate.yaml"], code: 1, expect: ["name_surrogate.yaml:1: name:", "not valid Unicode"]}
- {id: error-file-seed-huge, args: [drift, "{robots}/differential.yaml", --errors, "{bad}/errors/seed_huge.yaml", --omega, "1,1", --runs, "5", --out, "{out}"], code: 1, expect: ["seed_huge.yaml:2: seed:", "must be less than 9223372036854775808, got 99999999999999999999999999999"]}
- {id: error-file-radius-bias-to-zero, args: [drift, "{robots}/differential.yaml", --errors, "{bad}/errors/radius_bias_to_zero.yaml", --omega, "1,1", --runs, "5", --out, "{out}"], code: 1, expect: ["radius_bias_to_zero.yaml:4: wheels.all.a:", "a radius of"]}
