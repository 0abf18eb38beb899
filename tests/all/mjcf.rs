//! `vdcgen export mjcf`: the MJCF read back by an XML parser that shares nothing with the writer
//! (roxmltree), checked against the model it came from: one body per frame and per model body,
//! the masses, a joint per moving frame, a motor per actuator in vdcgen's order, and every loop
//! closed at the written configuration (composed here from the XML's own poses). The physics is
//! checked by MuJoCo itself in python/tests/test_mujoco.py. And the refusals: a model MuJoCo
//! cannot take, a name that is not an identifier, a missing model file.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use vdcgen::codegen::model::{Joint, Model};
use vdcgen::export::mjcf::{self, ExportError};

fn models() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut v = vec![root.join("model.yaml")];
    for dir in ["tests/models", "benches/models"] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(root.join(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
            .collect();
        files.sort();
        v.extend(files);
    }
    v
}

fn numbers(s: &str) -> Vec<f64> {
    s.split_whitespace().map(|t| t.parse().unwrap_or_else(|_| panic!("`{t}` is a number"))).collect()
}

/// Every body's world pose at the written configuration, composed from the XML's `pos` and
/// `quat` down the tree.
fn world_poses(root: roxmltree::Node) -> HashMap<String, (Vector3<f64>, Matrix3<f64>)> {
    fn walk(
        node: roxmltree::Node,
        pos: Vector3<f64>,
        rot: Matrix3<f64>,
        out: &mut HashMap<String, (Vector3<f64>, Matrix3<f64>)>,
    ) {
        for b in node.children().filter(|n| n.has_tag_name("body")) {
            let p = b.attribute("pos").map_or(vec![0.0; 3], numbers);
            let q = b.attribute("quat").map_or(vec![1.0, 0.0, 0.0, 0.0], numbers);
            let r = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
            let (wp, wr) =
                (pos + rot * Vector3::new(p[0], p[1], p[2]), rot * r.to_rotation_matrix().into_inner());
            out.insert(b.attribute("name").unwrap().to_string(), (wp, wr));
            walk(b, wp, wr, out);
        }
    }
    let mut out = HashMap::new();
    walk(root, Vector3::zeros(), Matrix3::identity(), &mut out);
    out
}

#[test]
fn the_export_of_every_accepted_model_holds_the_model() {
    let mut exported = 0;
    for path in models() {
        let model = Model::from_path(&path).unwrap();
        let xml = match mjcf::mjcf(&model) {
            Ok(x) => x,
            // The one refusal among the test models, checked in `point_masses_alone_are_refused`.
            Err(ExportError::Unsupported(_)) if path.ends_with("point_loads.yaml") => continue,
            Err(e) => panic!("{}: {e}", path.display()),
        };
        exported += 1;
        let doc = roxmltree::Document::parse(&xml)
            .unwrap_or_else(|e| panic!("{}: not well formed: {e}", path.display()));
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "mujoco");
        assert_eq!(root.attribute("model"), Some(model.name.as_str()));
        let all = |tag: &str| doc.descendants().filter(move |n| n.has_tag_name(tag)).collect::<Vec<_>>();

        // One body per frame and one per model body, with the model's mass exactly.
        let bodies = all("body");
        // And W, as `vdcgen.world`, turned so that gravity points along −z.
        assert_eq!(bodies.len(), 1 + model.frames.len() + model.bodies.len(), "{}", path.display());
        let w = bodies.iter().find(|b| b.attribute("name") == Some("vdcgen.world")).unwrap();
        let q = numbers(w.attribute("quat").unwrap());
        let up = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
        let g = numbers(
            doc.descendants().find(|n| n.has_tag_name("option")).unwrap().attribute("gravity").unwrap(),
        );
        let want = up * model.gravity;
        // Measured: at most 2.4e-15 m/s² over the models (rounding of the quaternion).
        assert!(
            (Vector3::new(g[0], g[1], g[2]) - want).norm() < 1e-13
                && want.x.abs() + want.y.abs() < 1e-12 * want.norm() + 1e-300,
            "{g:?}"
        );
        for f in &model.frames {
            assert!(bodies.iter().any(|b| b.attribute("name") == Some(f.name.as_str())), "frame {}", f.name);
        }
        for b in &model.bodies {
            let name = format!("{}.inertia", b.name);
            let node = bodies.iter().find(|n| n.attribute("name") == Some(name.as_str())).unwrap();
            let inertial = node.children().find(|n| n.has_tag_name("inertial")).unwrap();
            assert_eq!(numbers(inertial.attribute("mass").unwrap()), vec![b.mass], "{}", b.name);
            assert_eq!(numbers(inertial.attribute("pos").unwrap()), b.com.as_slice(), "{}", b.name);
            let parent = node.parent_element().unwrap().attribute("name");
            assert_eq!(parent, Some(model.frames[b.frame.0].name.as_str()));
        }
        let total: f64 = all("inertial").iter().map(|n| numbers(n.attribute("mass").unwrap())[0]).sum();
        let expected: f64 = model.bodies.iter().map(|b| b.mass).sum();
        assert!((total - expected).abs() <= 1e-12 * expected, "{total} vs {expected}");

        // A joint per moving frame, hinges on revolute and slides on prismatic frames, each
        // coordinate's joint named after it; the home keyframe has one value per joint.
        let joints: Vec<_> = all("joint")
            .into_iter()
            .filter(|j| j.parent_element().is_some_and(|b| b.has_tag_name("body")))
            .collect();
        let moving: Vec<_> = model.frames.iter().filter(|f| !matches!(f.joint, Joint::Fixed)).collect();
        assert_eq!(joints.len(), moving.len());
        for f in &moving {
            let body = bodies.iter().find(|b| b.attribute("name") == Some(f.name.as_str())).unwrap();
            let j = body.children().find(|n| n.has_tag_name("joint")).unwrap();
            let kind = if matches!(f.joint, Joint::Revolute(_)) { "hinge" } else { "slide" };
            assert_eq!(j.attribute("type"), Some(kind), "{}", f.name);
        }
        for c in &model.coordinates {
            let j = joints.iter().find(|j| j.attribute("name") == Some(c.name.as_str())).unwrap();
            assert_eq!(numbers(j.attribute("ref").unwrap()), vec![c.home], "{}", c.name);
        }
        let key = all("key");
        assert_eq!(key[0].attribute("name"), Some("home"));
        assert_eq!(numbers(key[0].attribute("qpos").unwrap()).len(), joints.len());

        // The motors in the order of vdcgen's actuator outputs: cylinders, then drives.
        let motors: Vec<_> = all("motor").iter().map(|m| m.attribute("name").unwrap().to_string()).collect();
        let mut want: Vec<String> = model.cylinders.iter().map(|c| c.name.clone()).collect();
        want.extend(model.drives.iter().map(|d| d.name.clone()));
        assert_eq!(motors, want);

        // Every loop closed where the bodies are written: the connect's anchor in body1 lands
        // on body2's origin (a rod tip on its tip frame) or on the output link's pin.
        let poses = world_poses(doc.descendants().find(|n| n.has_tag_name("worldbody")).unwrap());
        let connects = all("connect");
        let four_bars = model.structures.iter().filter(|s| s.revolute.four_bar.is_some()).count();
        assert_eq!(connects.len(), model.structures.len() + four_bars);
        for c in &connects {
            let (p1, r1) = poses[c.attribute("body1").unwrap()];
            let (p2, r2) = poses[c.attribute("body2").unwrap()];
            let a = numbers(c.attribute("anchor").unwrap());
            let at = p1 + r1 * Vector3::new(a[0], a[1], a[2]);
            let pin = model
                .structures
                .iter()
                .filter_map(|s| s.revolute.four_bar.as_ref())
                .find(|fb| model.frames[fb.output_frame.0].name == c.attribute("body2").unwrap())
                .map_or(Vector3::zeros(), |fb| Vector3::new(fb.output_pin[0], fb.output_pin[1], 0.0));
            let gap = (at - (p2 + r2 * pin)).norm();
            // Measured: at most 2.0e-15 m (rounding of the written poses).
            assert!(gap < 1e-12, "{}: {} is {gap} m open", path.display(), c.attribute("name").unwrap());
        }
    }
    assert!(exported >= 10, "{exported} models exported");
}

#[test]
fn point_masses_alone_are_refused() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models/point_loads.yaml");
    let err = mjcf::mjcf(&Model::from_path(path).unwrap()).unwrap_err();
    assert!(matches!(err, ExportError::Unsupported(_)), "{err:?}");
    assert!(
        err.to_string().contains("frame `B41` moves") && err.to_string().contains("point masses only"),
        "{err}"
    );
}

#[test]
fn a_name_that_is_not_an_identifier_never_reaches_the_xml() {
    // Only a hand-built model can hold one: the model validator refuses such names.
    let mut model = Model::from_path(Path::new(env!("CARGO_MANIFEST_DIR")).join("model.yaml")).unwrap();
    model.frames[1].name = "B11\"/><evil x=\"".into();
    let err = mjcf::mjcf(&model).unwrap_err();
    assert!(matches!(err, ExportError::Name { kind: "frame", .. }), "{err:?}");
    // The model's own name is free text: escaped, it reads back unchanged.
    let mut model = Model::from_path(Path::new(env!("CARGO_MANIFEST_DIR")).join("model.yaml")).unwrap();
    model.name = "crane \"A\" <&> 'B'\n".into();
    let xml = mjcf::mjcf(&model).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    assert_eq!(doc.root_element().attribute("model"), Some(model.name.as_str()));
}

fn vdcgen(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vdcgen"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the vdcgen binary runs")
}

#[test]
fn the_command_writes_the_file_and_refuses_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("crane.xml");
    let o = vdcgen(&["export", "mjcf", "--model", "model.yaml", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let written = std::fs::read_to_string(&out).unwrap();
    assert_eq!(written, mjcf::mjcf(&Model::from_path("model.yaml").unwrap()).unwrap());

    let o = vdcgen(&["export", "mjcf", "--model", "no/such/model.yaml", "-o", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("no/such/model.yaml"), "{err}");

    let bad = dir.path().join("refused.xml");
    let o =
        vdcgen(&["export", "mjcf", "--model", "tests/models/point_loads.yaml", "-o", bad.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("tests/models/point_loads.yaml: cannot export to MJCF: frame `B41` moves"), "{err}");
    assert!(!bad.exists(), "nothing is written for a refused model");

    let o = vdcgen(&["export", "mjcf", "--model", "model.yaml", "--timestep", "-1"]);
    assert_eq!(o.status.code(), Some(2));
}
