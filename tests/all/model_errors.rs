//! The broken-model corpus (`tests/broken/`, see its README): every mistake in a model file is
//! refused with the file, line, field path and a message saying what is wrong, and a file with
//! several independent mistakes reports all of them in one run. The project's own models must
//! keep loading.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use vdcgen_codegen::model::{Model, ModelError};

/// `(file, fragment, line, field)`: loading `tests/broken/<file>` fails with an error whose
/// message contains `fragment`, located at `line`, naming `field` (`""`: no field, as for YAML
/// syntax errors). A file listed `n` times must give exactly `n` errors, one per row.
const CASES: &[(&str, &str, usize, &str)] = &[
    // YAML syntax and shape (serde_yaml's errors, necessarily alone).
    ("syntax_unclosed_list.yaml", "YAML syntax error: did not find expected ',' or ']'", 11, ""),
    ("syntax_tab_indent.yaml", "YAML syntax error: found a tab character that violates indentation", 13, ""),
    ("duplicate_key.yaml", "`mass` is given twice in the same mapping", 61, "bodies[1].mass"),
    ("unknown_field.yaml", "unknown field `strok`", 20, "cylinders[0].strok"),
    // Every unknown field in one run, not only the first; the field a typo leaves missing is
    // not reported as well.
    ("unknown_fields.yaml", "unknown field `strok`", 20, "cylinders[0].strok"),
    ("unknown_fields.yaml", "unknown field `hom`", 41, "structures[0].prismatic.hom"),
    ("unknown_fields.yaml", "unknown field `translaton`", 44, "structures[0].prismatic.mount.translaton"),
    ("unknown_fields.yaml", "unknown field `frequncy`", 81, "reference_motion[1].frequncy"),
    ("unknown_field_and_wrong_type.yaml", "unknown field `rod_ofset`", 22, "cylinders[0].rod_ofset"),
    ("unknown_field_and_wrong_type.yaml", "wrong type: found sequence", 60, "bodies[1].mass"),
    ("missing_field.yaml", "missing field `home`", 31, "structures[0].revolute.home"),
    ("wrong_type.yaml", "wrong type: found sequence", 60, "bodies[1].mass"),
    ("wrong_length.yaml", "wrong number of elements: found 2", 61, "bodies[1].com"),
    ("empty_file.yaml", "the model file is empty", 1, ""),
    // Expressions and constants.
    (
        "bad_expression.yaml",
        "unexpected end of input at character 6 of `1.6 +`",
        33,
        "structures[0].revolute.home",
    ),
    ("undefined_constant.yaml", "undefined constant `L2`", 35, "structures[0].revolute.pivot_to_joint"),
    ("constant_cycle.yaml", "constant `L` is defined through itself: L → Lt → L", 6, "constants.L"),
    ("constant_cycle.yaml", "constant `Lt` is defined through itself: Lt → L → Lt", 7, "constants.Lt"),
    ("not_finite.yaml", "value is NaN", 65, "bodies[2].mass"),
    // Impossible numbers.
    ("negative_mass.yaml", "mass must be positive, found -40", 60, "bodies[1].mass"),
    ("zero_length.yaml", "length must be positive, found 0", 36, "structures[0].revolute.joint_to_tip"),
    ("tiny_length.yaml", "is too small to be a lever arm", 36, "structures[0].revolute.joint_to_tip"),
    ("negative_stroke.yaml", "stroke must be positive, found -1", 26, "cylinders[1].stroke"),
    ("zero_bore.yaml", "bore must be positive, found 0", 24, "cylinders[1].bore"),
    (
        "rod_not_below_bore.yaml",
        "rod diameter 0.08 m is not smaller than the bore 0.08 m",
        19,
        "cylinders[0].rod",
    ),
    ("dead_length_negative.yaml", "dead length must be positive, found -0.5", 21, "cylinders[0].dead_length"),
    (
        "dead_length_missing.yaml",
        "drives a revolute segment but has no dead length",
        17,
        "cylinders[0].dead_length",
    ),
    ("rod_offset_outside.yaml", "rod offset 0.6 m is not inside [0, 0.5) m", 22, "cylinders[0].rod_offset"),
    (
        "dead_length_on_prismatic.yaml",
        "cylinder `extension` drives a prismatic segment, which has no triangle",
        27,
        "cylinders[1].dead_length",
    ),
    ("sign_invalid.yaml", "sign is 2", 32, "structures[0].revolute.joint_angle.sign"),
    (
        "return_pressure.yaml",
        "return pressure 20000000 Pa is not inside [0, supply pressure",
        73,
        "hydraulics.return_pressure",
    ),
    ("alias_lines.yaml", "rod diameter 0.08 m is not smaller than the bore 0.08 m", 19, "cylinders[0].rod"),
    ("alias_lines.yaml", "stroke must be positive, found -0.4", 20, "cylinders[0].stroke"),
    // Inertia tensors and rotations.
    (
        "inertia_asymmetric.yaml",
        "inertia tensor is not symmetric: row 0 column 1 is 0.1, row 1 column 0 is 0",
        62,
        "bodies[1].inertia[1][0]",
    ),
    (
        "inertia_not_positive.yaml",
        "inertia tensor is not positive semidefinite: principal moment -3.000000 is negative",
        57,
        "bodies[0].inertia",
    ),
    (
        "inertia_zero_triangle.yaml",
        "violate the triangle inequality: 3.000000 > 0.000000 + 0.000000",
        62,
        "bodies[1].inertia",
    ),
    (
        "inertia_triangle.yaml",
        "violate the triangle inequality: 3.000000 > 0.100000 + 0.100000",
        62,
        "bodies[1].inertia",
    ),
    ("rotation_not_orthonormal.yaml", "rotation matrix is not orthonormal", 51, "frames[0].rotation"),
    (
        "rotation_reflection.yaml",
        "rotation matrix has determinant -1.000000: a reflection",
        51,
        "frames[0].rotation",
    ),
    (
        "rotation_two_axes.yaml",
        "an axis rotation names exactly one axis, this one names 2",
        14,
        "base.rotation",
    ),
    // Frame references.
    (
        "undefined_parent.yaml",
        "frame `D1` is fixed to frame `B5`, which is not declared",
        49,
        "frames[0].parent",
    ),
    ("duplicate_frame.yaml", "frame `B31` is declared twice (first at line 38", 48, "frames[0].name"),
    ("frame_case_collision.yaml", "frame `b11` collides with frame `B11`", 48, "frames[0].name"),
    ("frame_cycle.yaml", "frames form a cycle of parents: `E1` → `E2` → `E1`", 52, "frames[1].parent"),
    (
        "unknown_body_frame.yaml",
        "body `boom` is attached to frame `B1`, which is not declared",
        59,
        "bodies[1].frame",
    ),
    (
        "unknown_end_effector.yaml",
        "the end effector is frame `D2`, which is not declared",
        69,
        "end_effector",
    ),
    (
        "unknown_structure_base.yaml",
        "structure `boom` is mounted on frame `Bc2`, which is not declared",
        38,
        "structures[0].revolute.frames.base",
    ),
    (
        "structure_on_own_frame.yaml",
        "structure `boom` is mounted on frame `B11`, one of the frames it creates",
        38,
        "structures[0].revolute.frames.base",
    ),
    ("world_frame_name.yaml", "`World` is the name of the world frame", 48, "frames[0].name"),
    // Names that generated code could not use.
    (
        "bad_frame_name.yaml",
        "frame name `D 1` is not usable as an identifier: it contains ` `",
        48,
        "frames[0].name",
    ),
    (
        "keyword_body_name.yaml",
        "body name `struct` is not usable as an identifier: it is a Rust keyword",
        58,
        "bodies[1].name",
    ),
    (
        "bad_cylinder_name.yaml",
        "cylinder name `2lift` is not usable as an identifier: it starts with `2`",
        17,
        "cylinders[0].name",
    ),
    (
        "duplicate_coordinate.yaml",
        "coordinate `Theta1` collides with coordinate `theta1`",
        40,
        "structures[0].prismatic.coordinate",
    ),
    ("duplicate_body.yaml", "body `boom` is declared twice (first at line 58", 63, "bodies[2].name"),
    ("bad_model_name.yaml", "the model name contains `\"`", 3, "name"),
    ("long_model_name.yaml", "the model name is 90 characters long", 3, "name"),
    // Cylinders and segments.
    ("unknown_cylinder.yaml", "no cylinder named `lfit`", 37, "structures[0].revolute.cylinder"),
    ("unused_cylinder.yaml", "cylinder `spare` drives no segment", 27, "cylinders[2].name"),
    (
        "cylinder_twice.yaml",
        "cylinder `lift` already drives the segment at line 37",
        43,
        "structures[0].prismatic.cylinder",
    ),
    ("cylinder_twice.yaml", "cylinder `extension` drives no segment", 23, "cylinders[1].name"),
    // Triangle geometry, home and ranges.
    (
        "triangle_cannot_close.yaml",
        "the triangle of cylinder `lift` cannot close anywhere in its stroke",
        37,
        "structures[0].revolute.cylinder",
    ),
    (
        "home_outside_stroke.yaml",
        "cylinder `lift` would be at stroke -0.1320 m, outside its stroke [0, 0.4] m",
        33,
        "structures[0].revolute.home",
    ),
    ("home_flat_triangle.yaml", "the triangle of cylinder `lift` is flat", 33, "structures[0].revolute.home"),
    ("range_empty.yaml", "range [2, 1] rad is empty", 34, "structures[0].revolute.range"),
    (
        "range_excludes_home.yaml",
        "home θ = 1.6000 rad (91.67°) is outside the declared range [1.7000, 2.0000] rad",
        34,
        "structures[0].revolute.range",
    ),
    (
        "range_outside_stroke.yaml",
        "at the range's minimum θ = 0.8000 rad (45.84°) cylinder `lift` would be at stroke 0.4243 m",
        34,
        "structures[0].revolute.range[0]",
    ),
    ("range_crosses_flat.yaml", "goes flat and changes assembly branch", 34, "structures[0].revolute.range"),
    (
        "prismatic_home_outside.yaml",
        "home stroke 1.5 m is outside the stroke of cylinder `extension`, [0, 1] m",
        41,
        "structures[0].prismatic.home",
    ),
    (
        "prismatic_range_outside.yaml",
        "range end 1.2 m is outside the stroke of cylinder `extension`, [0, 1] m",
        42,
        "structures[0].prismatic.range[1]",
    ),
    // Reference motion.
    ("reference_amplitude.yaml", "leaving its declared range", 80, "reference_motion[0].amplitude"),
    (
        "reference_amplitude_stroke.yaml",
        "leaving the range where every stroke stays inside its cylinder, [0.9221, 2.1682] rad",
        79,
        "reference_motion[0].amplitude",
    ),
    (
        "reference_negative_frequency.yaml",
        "frequency is negative, -0.1 Hz",
        81,
        "reference_motion[1].frequency",
    ),
    ("reference_unknown_coordinate.yaml", "no coordinate named `x3`", 81, "reference_motion[1].coordinate"),
    (
        "reference_twice.yaml",
        "coordinate `theta1` already has a reference motion",
        81,
        "reference_motion[1].coordinate",
    ),
    ("reference_kind_unknown.yaml", "unknown motion kind `velocty`", 80, "reference_motion[0].kind"),
    (
        "reference_velocity_range.yaml",
        "swings over [1.6000, 2.0775] rad ([91.67°, 119.03°]) (home + (A/ω)(1 − cos ωt)",
        80,
        "reference_motion[0].amplitude",
    ),
    // Cartesian motion.
    ("cartesian_no_points.yaml", "the Cartesian motion has no points", 85, "cartesian_motion.points"),
    (
        "cartesian_point_length.yaml",
        "point has 3 coordinates, the motion's axes are 2 (x, y)",
        85,
        "cartesian_motion.points[1]",
    ),
    ("cartesian_bad_axis.yaml", "no world axis named `w`", 84, "cartesian_motion.axes[1]"),
    (
        "cartesian_duration.yaml",
        "segment duration must be positive, found 0",
        87,
        "cartesian_motion.segment_duration",
    ),
    ("cartesian_errors.yaml", "axis `x` is listed twice", 84, "cartesian_motion.axes[1]"),
    (
        "cartesian_errors.yaml",
        "point has 1 coordinate, the motion's axes are 2",
        85,
        "cartesian_motion.points[1]",
    ),
    (
        "cartesian_errors.yaml",
        "segment duration must be positive, found -4",
        87,
        "cartesian_motion.segment_duration",
    ),
    // Independent mistakes, all reported in one run.
    ("many_errors.yaml", "rod diameter 0.09 m is not smaller than the bore 0.08 m", 19, "cylinders[0].rod"),
    ("many_errors.yaml", "mass must be positive, found 0", 55, "bodies[0].mass"),
    (
        "many_errors.yaml",
        "body `telescope` is attached to frame `B99`, which is not declared",
        64,
        "bodies[2].frame",
    ),
    ("many_errors.yaml", "frequency is negative, -0.2 Hz", 80, "reference_motion[0].frequency"),
    // The controller's section and the cylinders' friction and leakage.
    ("controller_unknown_field.yaml", "unknown field `sample_tme`", 84, "controller.sample_tme"),
    ("controller_negative_gain.yaml", "gain must be positive, found -3", 84, "controller.joint_gain"),
    (
        "controller_filter_nyquist.yaml",
        "cutoff 60 Hz is not below the Nyquist frequency 1/(2T) = 50 Hz",
        85,
        "controller.input_filter",
    ),
    ("controller_unknown_coordinate.yaml", "no coordinate named `x3`", 84, "controller.joint_gain.x3"),
    ("controller_unknown_body.yaml", "no body named `bom`", 86, "controller.bodies.overrides.bom"),
    ("controller_bounds_order.yaml", "bounds [1.3, 0.7] are in the wrong order", 84, "controller.bodies.bounds"),
    (
        "controller_initial_outside.yaml",
        "the initial factor 0.5 of `m` is outside its bounds [0.7, 1.3]",
        86,
        "controller.bodies.overrides.telescope.initial",
    ),
    ("controller_unknown_axis.yaml", "no world axis named `w`", 84, "controller.cartesian.axes[1]"),
    ("controller_no_axis.yaml", "no axis is controlled", 84, "controller.cartesian.axes"),
    (
        "controller_cylinders_without_hydraulics.yaml",
        "actuator-level controller data need the model's hydraulic data, which lacks `hose_volumes` of cylinder `lift`",
        85,
        "controller.cylinders",
    ),
    (
        "controller_required_acceleration.yaml",
        "invalid value: found string \"numeric\"",
        84,
        "controller.required_acceleration",
    ),
    (
        "controller_difference_typo.yaml",
        "unknown field `diference`",
        84,
        "controller.required_acceleration.diference",
    ),
    (
        "controller_friction_negative.yaml",
        "Coulomb force (extending) must not be negative, found -100",
        23,
        "cylinders[0].friction.coulomb[0]",
    ),
    (
        "controller_leakage_negative.yaml",
        "leakage coefficient must not be negative, found -1e-16",
        27,
        "cylinders[1].leakage",
    ),
    ("controller_unknown_cylinder.yaml", "no cylinder named `lfit`", 89, "controller.cylinders.lfit"),
    (
        "controller_unknown_cylinder_field.yaml",
        "unknown field `positon_gain`",
        89,
        "controller.cylinders.lift.positon_gain",
    ),
    (
        "controller_friction_outside.yaml",
        "the initial estimate 4000 of `F_C+` is outside its bounds [0, 3000]",
        91,
        "controller.cylinders.lift.friction.upper",
    ),
    (
        "controller_valve_bounds.yaml",
        "the initial factor 1 of `cp1` is outside its bounds [1.1, 1.4]",
        89,
        "controller.cylinders.extension.valve.bounds",
    ),
    ("controller_many_errors.yaml", "gain must be positive, found 0", 84, "controller.joint_gain"),
    ("controller_many_errors.yaml", "axis `x` is listed twice", 85, "controller.cartesian.axes[1]"),
    ("controller_many_errors.yaml", "damping must not be negative, found -0.1", 85, "controller.cartesian.damping"),
    (
        "controller_many_errors.yaml",
        "cutoff 1000 Hz is not below the Nyquist frequency 1/(2T) = 500 Hz",
        86,
        "controller.input_filter",
    ),
    ("controller_many_errors.yaml", "wrong number of elements: found 2", 87, "controller.bodies.rate"),
    // The plant's joint damping (`joint_damping:`).
    ("joint_damping_unknown_field.yaml", "unknown field `defualt`", 84, "joint_damping.defualt"),
    (
        "joint_damping_unknown_coordinate.yaml",
        "no coordinate named `theta`",
        85,
        "joint_damping.coordinates.theta",
    ),
    ("joint_damping_negative.yaml", "joint damping must not be negative, found -0.1", 84, "joint_damping.default"),
    ("joint_damping_not_finite.yaml", "value is inf", 85, "joint_damping.coordinates.x2"),
    ("joint_damping_errors.yaml", "joint damping must not be negative, found -0.1", 84, "joint_damping.default"),
    ("joint_damping_errors.yaml", "non-finite result (inf)", 86, "joint_damping.coordinates.theta1"),
    ("joint_damping_errors.yaml", "joint damping must not be negative, found -5", 87, "joint_damping.coordinates.x2"),
    // Cylinder groups and linkages.
    ("cylinder_count_zero.yaml", "count 0 is outside 1 to 8", 20, "cylinders[0].count"),
    ("four_bar_cannot_close.yaml", "the four-bar of cylinder `lift` cannot close", 33, "structures[0].revolute.home"),
    ("joint_damping_errors.yaml", "no coordinate named `thta1`", 88, "joint_damping.coordinates.thta1"),
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn broken(file: &str) -> PathBuf {
    root().join("tests/broken").join(file)
}

/// The `.yaml` files of a directory, sorted.
fn yaml_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    v.sort();
    v
}

/// Whether `e` is the error a row describes.
fn matches(e: &ModelError, file: &str, fragment: &str, line: usize, field: &str) -> bool {
    let text = e.to_string();
    text.contains(&format!("{file}:{line}:"))
        && text.contains(fragment)
        && (field.is_empty()
            || text.contains(&format!("= field: {field}\n"))
            || text.ends_with(&format!("= field: {field}")))
        && (!field.is_empty() || e.path.is_empty())
}

#[test]
fn every_broken_model_is_refused_with_all_its_errors_located() {
    let files: BTreeSet<&str> = CASES.iter().map(|c| c.0).collect();
    let mut failures = Vec::new();
    for file in &files {
        let rows: Vec<_> = CASES.iter().filter(|c| c.0 == *file).collect();
        let errors = match Model::from_path(broken(file)) {
            Ok(_) => {
                failures.push(format!("{file}: loaded without error"));
                continue;
            }
            Err(e) => e,
        };
        let all = errors.to_string();
        if errors.0.len() != rows.len() {
            failures.push(format!("{file}: {} errors, expected {}:\n{all}", errors.0.len(), rows.len()));
        }
        // Every row matched by its own error.
        let mut used = vec![false; errors.0.len()];
        for (_, fragment, line, field) in rows {
            match errors
                .0
                .iter()
                .enumerate()
                .position(|(i, e)| !used[i] && matches(e, file, fragment, *line, field))
            {
                Some(i) => used[i] = true,
                None => failures.push(format!(
                    "{file}: no error with `{fragment}` at line {line}, field `{field}`; got:\n{all}"
                )),
            }
        }
        if errors.0.len() > 1 && !all.contains(&format!("error: the model has {} errors", errors.0.len())) {
            failures.push(format!("{file}: the summary line is missing:\n{all}"));
        }
    }
    assert!(failures.is_empty(), "{} problems:\n\n{}", failures.len(), failures.join("\n\n"));
}

#[test]
fn the_corpus_and_the_table_list_the_same_files() {
    let on_disk: BTreeSet<String> = yaml_files(&root().join("tests/broken"))
        .iter()
        .map(|p| p.file_name().and_then(|n| n.to_str()).unwrap_or_default().to_string())
        .filter(|n| n != "valid_baseline.yaml")
        .collect();
    let listed: BTreeSet<String> = CASES.iter().map(|c| c.0.to_string()).collect();
    assert_eq!(on_disk, listed, "tests/broken/*.yaml and CASES differ");
    assert!(on_disk.len() >= 30, "the corpus has only {} broken models", on_disk.len());
}

#[test]
fn broken_models_are_small_described_copies_of_the_baseline() {
    let baseline = std::fs::read_to_string(broken("valid_baseline.yaml")).expect("baseline");
    let base_lines: BTreeSet<&str> = baseline.lines().skip(2).collect();
    for (file, ..) in CASES {
        let text = std::fs::read_to_string(broken(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(text.starts_with("# Broken: "), "{file} does not start with a `# Broken:` description");
        assert!(text.lines().count() <= 100, "{file} is not small");
        if text.lines().count() > 2 {
            let lines: BTreeSet<&str> = text.lines().skip(2).collect();
            let changed = lines.symmetric_difference(&base_lines).count();
            assert!((1..=10).contains(&changed), "{file}: {changed} lines differ from the baseline");
        }
    }
}

#[test]
fn a_file_with_independent_mistakes_reports_every_one() {
    let errors = Model::from_path(broken("many_errors.yaml")).expect_err("many_errors.yaml must not load");
    assert!(errors.0.len() >= 3, "only {} errors:\n{errors}", errors.0.len());
    let lines: BTreeSet<Option<usize>> = errors.0.iter().map(|e| e.line).collect();
    assert_eq!(lines.len(), errors.0.len(), "errors on distinct lines:\n{errors}");
    // In file order.
    let ordered: Vec<Option<usize>> = errors.0.iter().map(|e| e.line).collect();
    assert!(ordered.windows(2).all(|w| w[0] <= w[1]), "errors not in file order:\n{errors}");
}

#[test]
fn every_unknown_field_is_reported_in_file_order_with_its_suggestion() {
    let errors =
        Model::from_path(broken("unknown_fields.yaml")).expect_err("unknown_fields.yaml must not load");
    let found: Vec<(Option<usize>, Option<usize>, &str)> =
        errors.0.iter().map(|e| (e.line, e.column, e.path.as_str())).collect();
    // Lines and columns of the keys (not of their values), in file order.
    assert_eq!(
        found,
        [
            (Some(20), Some(5), "cylinders[0].strok"),
            (Some(41), Some(7), "structures[0].prismatic.hom"),
            (Some(44), Some(29), "structures[0].prismatic.mount.translaton"),
            (Some(81), Some(39), "reference_motion[1].frequncy"),
        ],
        "{errors}"
    );
    for (e, meant) in errors.0.iter().zip(["stroke", "home", "translation", "frequency"]) {
        let hint = format!("(did you mean `{meant}`?)");
        assert!(e.expected.as_deref().is_some_and(|x| x.ends_with(&hint)), "no `{hint}`:\n{e}");
    }
    // Fifty-one unknown fields: the first fifty are reported, and nothing hangs.
    let baseline = std::fs::read_to_string(broken("valid_baseline.yaml")).expect("baseline");
    let extra: String = (0..51).map(|i| format!("    extra_{i}: {i}\n")).collect();
    let text = baseline.replacen("    stroke: 0.4\n", &format!("    stroke: 0.4\n{extra}"), 1);
    let errors = Model::from_str_named(&text, "many.yaml").expect_err("unknown fields must be refused");
    assert!(errors.0.iter().all(|e| e.message.starts_with("unknown field `extra_")), "{errors}");
    assert_eq!(errors.0.len(), 50, "{errors}");
}

/// An unknown coordinate under `joint_damping.coordinates` lists the model's coordinates and
/// suggests the likely one.
#[test]
fn joint_damping_suggests_the_coordinate_meant() {
    for file in ["joint_damping_unknown_coordinate.yaml", "joint_damping_errors.yaml"] {
        let errors = Model::from_path(broken(file)).expect_err(file);
        let e = errors.0.iter().find(|e| e.message.starts_with("no coordinate named")).expect(file);
        assert_eq!(
            e.expected.as_deref(),
            Some("one of `theta1`, `x2` (did you mean `theta1`?)"),
            "{file}:\n{e}"
        );
    }
}

#[test]
fn the_baseline_loads_and_its_declared_ranges_bound_the_coordinates() {
    let model = Model::from_path(broken("valid_baseline.yaml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        model.coordinates.iter().map(|c| c.range).collect::<Vec<_>>(),
        [Some((1.0, 2.0)), Some((0.1, 0.9))]
    );
    assert_eq!(model.coordinate_ranges(), [(1.0, 2.0), (0.1, 0.9)]);
    // Without the declared ranges: the stroke-feasible ones.
    let text = std::fs::read_to_string(broken("valid_baseline.yaml")).expect("baseline");
    let open: String =
        text.lines().filter(|l| !l.trim_start().starts_with("range:")).map(|l| format!("{l}\n")).collect();
    let model = Model::from_str_named(&open, "open.yaml").unwrap_or_else(|e| panic!("{e}"));
    let r = model.coordinate_ranges();
    assert!(model.coordinates.iter().all(|c| c.range.is_none()));
    assert!((r[0].0 - 0.922_076_648).abs() < 1e-6 && (r[0].1 - 2.168_202_743).abs() < 1e-6, "{r:?}");
    assert_eq!(r[1], (0.0, 1.0));
    // The ends of the feasible range put the cylinder at its stroke ends.
    let s = &model.structures[0].revolute;
    let ends = [s.stroke_at(r[0].0), s.stroke_at(r[0].1)];
    let stroke = model.cylinders[s.cylinder].stroke;
    assert!((ends[0] - stroke).abs() < 1e-9 && ends[1].abs() < 1e-9, "{ends:?}, stroke {stroke}");
}

/// Point masses (all principal moments zero) and thin rods (none about the axis, also when the
/// rod is rotated off the body frame's axes, so rounding leaves a tiny negative moment) load:
/// positive semidefinite tensors that satisfy the triangle inequality are real bodies.
#[test]
fn point_masses_and_thin_rods_load() {
    let baseline = std::fs::read_to_string(broken("valid_baseline.yaml")).expect("baseline");
    let boom = "inertia: [[0.2, 0, 0], [0, 3, 0], [0, 0, 3]]";
    assert!(baseline.contains(boom), "the baseline's boom inertia changed");
    // A thin rod along x, rotated by 30° about z: R·diag(0, 3, 3)·Rᵀ.
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let rotated = format!(
        "inertia: [[{xx:?}, {xy:?}, 0], [{xy:?}, {yy:?}, 0], [0, 0, 3]]",
        xx = 3.0 * s * s,
        xy = -3.0 * c * s,
        yy = 3.0 * c * c
    );
    for tensor in [
        "inertia: [[0, 0, 0], [0, 0, 0], [0, 0, 0]]",
        "inertia: [[0, 0, 0], [0, 3, 0], [0, 0, 3]]",
        rotated.as_str(),
    ] {
        let text = baseline.replace(boom, tensor);
        if let Err(e) = Model::from_str_named(&text, "semidefinite.yaml") {
            panic!("`{tensor}` must load:\n{e}");
        }
    }
    // Just below zero, beyond rounding: refused.
    let text = baseline.replace(boom, "inertia: [[-1e-6, 0, 0], [0, 3, 0], [0, 0, 3]]");
    let e = Model::from_str_named(&text, "negative.yaml").expect_err("a negative moment must be refused");
    assert!(e.to_string().contains("not positive semidefinite"), "{e}");
}

#[test]
fn the_projects_models_stay_valid() {
    let mut files = vec![root().join("model.yaml")];
    let tests = yaml_files(&root().join("tests/models"));
    assert!(!tests.is_empty(), "no test models found");
    files.extend(tests);
    for f in files {
        match Model::from_path(&f) {
            Err(e) => panic!("{} must load:\n{e}", f.display()),
            Ok(m) => assert!(m.warnings.is_empty(), "{} warns:\n{:?}", f.display(), m.warnings),
        }
    }
}

/// Unit mistakes that give valid numbers (millimetres as metres, degrees as radians) and a
/// model without bodies are warnings with file, line, field and the likely mistake; the model
/// still resolves.
#[test]
fn implausible_magnitudes_and_no_bodies_are_located_warnings() {
    let baseline = std::fs::read_to_string(broken("valid_baseline.yaml")).expect("baseline");
    let clean = Model::from_str_named(&baseline, "valid_baseline.yaml").unwrap_or_else(|e| panic!("{e}"));
    assert!(clean.warnings.is_empty(), "{:?}", clean.warnings);
    // A bore of 80 (millimetres), a rotation of 30 (degrees), a frame 1200 (millimetres) away.
    let text = baseline
        .replacen("    bore: 0.08\n", "    bore: 80\n    # (millimetres)\n", 1)
        .replacen("rotation: { z: 0.5 }", "rotation: { z: 30 }", 1)
        .replacen("    translation: [1.2, 0, 0]", "    translation: [1200, 0, 0]", 1);
    let model =
        Model::from_str_named(&text, "units.yaml").unwrap_or_else(|e| panic!("must still load:\n{e}"));
    let shown: Vec<String> = model.warnings.iter().map(ToString::to_string).collect();
    let found: Vec<(Option<usize>, &str)> =
        model.warnings.iter().map(|w| (w.line, w.path.as_str())).collect();
    assert_eq!(
        found,
        [
            (Some(14), "base.rotation.z"),
            (Some(18), "cylinders[0].bore"),
            (Some(51), "frames[0].translation[0]")
        ],
        "{shown:#?}"
    );
    assert!(shown[0].starts_with("warning: angle 30 rad is beyond ±2π"), "{}", shown[0]);
    assert!(shown[0].contains("did you give degrees? `30 * deg` is 0.523599 rad"), "{}", shown[0]);
    assert!(shown[1].contains("diameter 80 m is implausibly large (over 1 m)"), "{}", shown[1]);
    assert!(
        shown[1].contains("units.yaml:18:") && shown[1].contains("= field: cylinders[0].bore"),
        "{}",
        shown[1]
    );
    assert!(shown[1].contains("did you give millimetres? 80 mm is 0.08 m"), "{}", shown[1]);

    // No bodies: every force will be zero.
    let start = baseline.find("bodies:\n").expect("bodies");
    let end = baseline.find("end_effector:").expect("end_effector");
    let bodiless = format!("{}{}", &baseline[..start], &baseline[end..]);
    let model = Model::from_str_named(&bodiless, "bodiless.yaml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(model.warnings.len(), 1, "{:?}", model.warnings);
    assert!(model.warnings[0].to_string().contains("the model has no bodies"), "{}", model.warnings[0]);
    assert!(model.warnings[0].message.contains("will be zero"), "{}", model.warnings[0]);
}

/// The default model cites its published parameter table in the repository (`docs/`), not a
/// file outside it, and every cited file exists.
#[test]
fn the_default_models_citations_lead_to_files_in_the_repository() {
    let text = std::fs::read_to_string(root().join("model.yaml")).expect("model.yaml");
    assert!(!text.contains("shared/"), "model.yaml cites a file outside the repository");
    let cited: Vec<&str> = text
        .split(|c: char| c.is_whitespace() || "();,`".contains(c))
        .filter(|w| w.starts_with("docs/") && w.ends_with(".md"))
        .collect();
    assert!(cited.contains(&"docs/iha-manipulator.md"), "model.yaml does not cite docs/iha-manipulator.md");
    for c in cited {
        assert!(root().join(c).is_file(), "model.yaml cites {c}, which does not exist");
    }
}
