//! The reader on the test robots, and every bad-input case giving its named error.

use std::path::{Path, PathBuf};

use super::*;

fn robots_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/robots")
}

fn kr6_options() -> LoadOptions {
    LoadOptions {
        package_dirs: vec![PathBuf::from("/nonexistent"), robots_dir()],
        ..LoadOptions::default()
    }
}

/// A small 6R arm: `base` → j1 … j6 (all revolute about z, 0.1 m apart) → `tool0`.
/// `extra` is spliced in before `</robot>`; `replace` edits the text.
fn arm(extra: &str, replace: &[(&str, &str)]) -> String {
    let mut s =
        String::from("<?xml version=\"1.0\"?>\n<robot name=\"t\">\n  <link name=\"base\"/>\n");
    for i in 1..=6 {
        s += &format!("  <link name=\"l{i}\"/>\n");
    }
    s += "  <link name=\"tool0\"/>\n";
    for i in 1..=6 {
        let parent = if i == 1 {
            "base".to_string()
        } else {
            format!("l{}", i - 1)
        };
        s += &format!(
            "  <joint name=\"j{i}\" type=\"revolute\">\n    <parent link=\"{parent}\"/>\n    <child link=\"l{i}\"/>\n    <origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/>\n    <axis xyz=\"0 0 1\"/>\n    <limit lower=\"-3\" upper=\"3\" velocity=\"2\" effort=\"10\"/>\n  </joint>\n"
        );
    }
    s +=
        "  <joint name=\"t\" type=\"fixed\"><parent link=\"l6\"/><child link=\"tool0\"/></joint>\n";
    s += extra;
    s += "</robot>\n";
    for (from, to) in replace {
        assert!(s.contains(from), "{from}");
        s = s.replacen(from, to, 1);
    }
    s
}

fn parse(text: &str) -> Result<RobotDescription, UrdfError> {
    parse_urdf(
        text,
        Path::new("/cells/robots/t.urdf"),
        &LoadOptions::default(),
    )
}

#[test]
fn the_small_arm_parses_with_tool0_as_tip() {
    let d = parse(&arm("", &[])).unwrap();
    assert_eq!(
        (d.base_link.as_str(), d.tip_link.as_str()),
        ("base", "tool0")
    );
    assert_eq!(d.joints[2].name, "j3");
    assert_eq!((d.joints[0].lower_rad, d.joints[0].upper_rad), (-3.0, 3.0));
    let tip = crate::kinematics::chain_base_from_tip(&d.chain, &[0.0; 6]);
    assert!((tip.translation.vector.z - 0.6).abs() < 1e-15);
    assert_eq!(d.bodies[6].links, vec!["l6", "tool0"]);
}

#[test]
fn kr6_reads_shapes_the_package_mesh_and_folds_tool0() {
    let d = load_urdf(&robots_dir().join("kr6_r700.urdf"), &kr6_options()).unwrap();
    assert_eq!(d.robot_name, "kuka_kr6r700sixx_opw");
    assert_eq!(d.bodies[0].links, vec!["base_link", "base"]);
    assert_eq!(d.bodies[6].links, vec!["link_6", "tool0"]);
    assert!(d.ignored_links.is_empty(), "{:?}", d.ignored_links);
    assert!(!d.has_inertials());
    let Geometry::Mesh(m) = &d.bodies[6].collisions[0].geometry else {
        panic!("{:?}", d.bodies[6].collisions);
    };
    assert_eq!(
        m.path,
        robots_dir().join("kr6_description/meshes/flange.stl")
    );
    assert_eq!(m.vertices_m.len(), 36);
    let max = m
        .vertices_m
        .iter()
        .map(|p| p.coords.amax())
        .fold(0.0, f64::max);
    assert!((max - 0.05).abs() < 1e-9, "{max}");
    assert!(matches!(
        d.bodies[2].collisions[0].geometry,
        Geometry::Box { size_m } if size_m == [0.34, 0.12, 0.12]
    ));
    assert!((d.joints[1].lower_rad + 190f64.to_radians()).abs() < 1e-15);
}

#[test]
fn ur10_reads_its_inertials_and_the_side_link() {
    let d = load_urdf(&robots_dir().join("ur10.urdf"), &LoadOptions::default()).unwrap();
    assert!(d.has_inertials());
    assert_eq!(d.bodies[0].links, vec!["base_link", "base_link_inertia"]);
    assert_eq!(d.bodies[2].links, vec!["upper_arm_link", "upper_arm_mid"]);
    assert!((d.bodies[2].mass_kg() - 12.7).abs() < 1e-12);
    assert!((d.joints[0].velocity_rad_s - 120f64.to_radians()).abs() < 1e-12);
}

#[test]
fn a_continuous_joint_gets_plus_minus_two_pi() {
    let text = arm(
        "",
        &[(
            "name=\"j4\" type=\"revolute\"",
            "name=\"j4\" type=\"continuous\"",
        )],
    );
    let d = parse(&text).unwrap();
    assert_eq!(d.joints[3].kind, ArmJointKind::Continuous);
    assert_eq!(d.joints[3].upper_rad, std::f64::consts::TAU);
}

#[test]
fn a_missing_file_is_a_read_error() {
    let e = load_urdf(
        Path::new("/nonexistent/robot.urdf"),
        &LoadOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(e, UrdfError::Read { ref file, .. } if file.ends_with("robot.urdf")),
        "{e}"
    );
}

#[test]
fn malformed_xml_names_line_and_column() {
    let text = arm("", &[("<child link=\"l3\"/>", "<child link=\"l3\">")]);
    let e = parse(&text).unwrap_err();
    let UrdfError::Xml { at, .. } = &e else {
        panic!("{e}");
    };
    assert!(at.line > 10, "{e}");
    assert!(e.to_string().starts_with("/cells/robots/t.urdf:"), "{e}");
}

#[test]
fn the_root_must_be_robot() {
    let e = parse("<sdf><model/></sdf>").unwrap_err();
    assert!(
        matches!(e, UrdfError::NotRobot { ref found, .. } if found == "sdf"),
        "{e}"
    );
}

#[test]
fn an_unknown_link_is_named_with_a_suggestion() {
    let e = parse(&arm(
        "",
        &[("<child link=\"l3\"/>", "<child link=\"l33\"/>")],
    ))
    .unwrap_err();
    let UrdfError::UnknownLink {
        joint,
        role,
        link,
        suggestion,
        at,
        ..
    } = &e
    else {
        panic!("{e}");
    };
    assert_eq!(
        (joint.as_str(), *role, link.as_str()),
        ("j3", "child", "l33")
    );
    assert!(suggestion.is_some() && at.line > 1, "{e}");
    let opt = LoadOptions {
        tip_link: Some("tool9".into()),
        ..LoadOptions::default()
    };
    let e = parse_urdf(&arm("", &[]), Path::new("t.urdf"), &opt).unwrap_err();
    assert!(
        matches!(
            e,
            UrdfError::UnknownOptionLink {
                option: "tip_link",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn a_cycle_and_two_parents_are_named() {
    let cycle = "  <link name=\"a\"/><link name=\"b\"/>\n  <joint name=\"ab\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n  <joint name=\"ba\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint>\n";
    let e = parse(&arm(cycle, &[])).unwrap_err();
    assert!(
        matches!(e, UrdfError::Cycle { ref link, .. } if link == "a" || link == "b"),
        "{e}"
    );
    let two =
        "  <joint name=\"x\" type=\"fixed\"><parent link=\"l1\"/><child link=\"l3\"/></joint>\n";
    let e = parse(&arm(two, &[])).unwrap_err();
    assert!(
        matches!(e, UrdfError::TwoParents { ref joint, ref other_joint, .. } if joint == "x" && other_joint == "j3"),
        "{e}"
    );
    let e = parse(&arm("  <link name=\"lonely\"/>\n", &[])).unwrap_err();
    assert!(
        matches!(e, UrdfError::Roots { ref roots, .. } if roots.len() == 2),
        "{e}"
    );
}

#[test]
fn five_or_seven_joints_are_a_count_error() {
    let opt = LoadOptions {
        tip_link: Some("l5".into()),
        ..LoadOptions::default()
    };
    let e = parse_urdf(&arm("", &[]), Path::new("t.urdf"), &opt).unwrap_err();
    assert!(
        matches!(e, UrdfError::JointCount { ref joints, .. } if joints.len() == 5),
        "{e}"
    );
    let seventh = "  <link name=\"l7\"/>\n  <joint name=\"j7\" type=\"revolute\"><parent link=\"tool0\"/><child link=\"l7\"/><limit lower=\"0\" upper=\"1\" velocity=\"1\" effort=\"1\"/></joint>\n";
    let opt = LoadOptions {
        tip_link: Some("l7".into()),
        ..LoadOptions::default()
    };
    let e = parse_urdf(&arm(seventh, &[]), Path::new("t.urdf"), &opt).unwrap_err();
    assert!(
        matches!(e, UrdfError::JointCount { ref joints, .. } if joints.len() == 7),
        "{e}"
    );
    assert!(e.to_string().contains("exactly 6 revolute joints"), "{e}");
}

#[test]
fn prismatic_and_mimic_joints_on_the_chain_are_refused() {
    let e = parse(&arm(
        "",
        &[(
            "name=\"j2\" type=\"revolute\"",
            "name=\"j2\" type=\"prismatic\"",
        )],
    ))
    .unwrap_err();
    assert!(
        matches!(e, UrdfError::UnsupportedJoint { ref joint, ref kind, .. } if joint == "j2" && kind == "prismatic"),
        "{e}"
    );
    let mimic = arm(
        "",
        &[(
            "<child link=\"l5\"/>",
            "<child link=\"l5\"/><mimic joint=\"j4\"/>",
        )],
    );
    let e = parse(&mimic).unwrap_err();
    assert!(
        matches!(e, UrdfError::Mimic { ref joint, .. } if joint == "j5"),
        "{e}"
    );
}

#[test]
fn tip_and_base_must_make_a_downward_chain() {
    let opt = LoadOptions {
        base_link: Some("l3".into()),
        tip_link: Some("l1".into()),
        ..LoadOptions::default()
    };
    let e = parse_urdf(&arm("", &[]), Path::new("t.urdf"), &opt).unwrap_err();
    assert!(matches!(e, UrdfError::TipNotBelowBase { .. }), "{e}");
    let text = arm(
        "  <link name=\"side\"/>\n  <joint name=\"s\" type=\"fixed\"><parent link=\"l2\"/><child link=\"side\"/></joint>\n",
        &[
            ("<link name=\"tool0\"/>", "<link name=\"tool1\"/>"),
            ("<child link=\"tool0\"/>", "<child link=\"tool1\"/>"),
        ],
    );
    let e = parse(&text).unwrap_err();
    assert!(
        matches!(e, UrdfError::AmbiguousTip { ref leaves, .. } if leaves.len() == 2),
        "{e}"
    );
}

#[test]
fn bad_values_and_missing_parts_name_the_element() {
    let e = parse(&arm("", &[("xyz=\"0 0 0.1\"", "xyz=\"0 0 abc\"")])).unwrap_err();
    assert!(
        matches!(e, UrdfError::BadValue { attribute: "xyz", ref element, .. } if element == "joint `j1`"),
        "{e}"
    );
    let e = parse(&arm(
        "",
        &[("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 0\"/>")],
    ))
    .unwrap_err();
    assert!(
        matches!(
            e,
            UrdfError::BadValue {
                attribute: "xyz",
                ..
            }
        ),
        "{e}"
    );
    let e = parse(&arm("", &[(" velocity=\"2\"", "")])).unwrap_err();
    assert!(
        matches!(
            e,
            UrdfError::MissingAttribute {
                attribute: "velocity",
                ..
            }
        ),
        "{e}"
    );
    let e = parse(&arm("", &[("lower=\"-3\"", "lower=\"4\"")])).unwrap_err();
    assert!(
        matches!(
            e,
            UrdfError::BadValue {
                attribute: "lower",
                ..
            }
        ),
        "{e}"
    );
    let e = parse(&arm("", &[("<link name=\"l2\"/>", "<link name=\"l1\"/>")])).unwrap_err();
    assert!(
        matches!(
            e,
            UrdfError::Duplicate {
                kind: "link",
                first_line: 4,
                ..
            }
        ),
        "{e}"
    );
    let sphere = "<link name=\"l2\"><collision><geometry><sphere radius=\"-1\"/></geometry></collision></link>";
    let e = parse(&arm("", &[("<link name=\"l2\"/>", sphere)])).unwrap_err();
    assert!(
        matches!(e, UrdfError::BadValue { attribute: "radius", ref element, .. } if element == "link `l2` <collision>"),
        "{e}"
    );
    let capsule = "<link name=\"l2\"><collision><geometry><capsule radius=\"1\"/></geometry></collision></link>";
    let e = parse(&arm("", &[("<link name=\"l2\"/>", capsule)])).unwrap_err();
    assert!(
        matches!(
            e,
            UrdfError::BadValue {
                attribute: "geometry",
                ..
            }
        ),
        "{e}"
    );
    let no_limit = arm(
        "",
        &[(
            "<limit lower=\"-3\" upper=\"3\" velocity=\"2\" effort=\"10\"/>",
            "",
        )],
    );
    let e = parse(&no_limit).unwrap_err();
    assert!(
        matches!(e, UrdfError::MissingElement { child: "limit", .. }),
        "{e}"
    );
}

fn mesh_link(filename: &str) -> String {
    format!(
        "<link name=\"l2\"><collision><geometry><mesh filename=\"{filename}\"/></geometry></collision></link>"
    )
}

#[test]
fn unreadable_meshes_name_link_and_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("t.urdf");
    std::fs::write(dir.path().join("bad.stl"), b"not an stl at all").unwrap();
    std::fs::write(dir.path().join("m.dae"), b"<COLLADA/>").unwrap();
    let case = |filename: &str, options: &LoadOptions| {
        let text = arm("", &[("<link name=\"l2\"/>", &mesh_link(filename))]);
        parse_urdf(&text, &file, options).unwrap_err()
    };
    let opts = LoadOptions::default();
    let e = case("bad.stl", &opts);
    assert!(
        matches!(e, UrdfError::Mesh { ref link, problem: MeshProblem::Malformed { .. }, .. } if link == "l2"),
        "{e}"
    );
    let e = case("m.dae", &opts);
    assert!(
        matches!(
            e,
            UrdfError::Mesh {
                problem: MeshProblem::Format { .. },
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string().contains("m.dae") && e.to_string().contains("must be STL"),
        "{e}"
    );
    let e = case("missing.stl", &opts);
    assert!(
        matches!(
            e,
            UrdfError::Mesh {
                problem: MeshProblem::Io(_),
                ..
            }
        ),
        "{e}"
    );
    let e = case("package://nope/meshes/x.stl", &kr6_options());
    assert!(
        matches!(e, UrdfError::Package { ref searched, .. } if searched.len() == 2),
        "{e}"
    );
    let flange = robots_dir().join("kr6_description/meshes/flange.stl");
    let tight = LoadOptions {
        mesh_limits: MeshLimits {
            max_bytes: 1 << 20,
            max_triangles: 4,
        },
        ..LoadOptions::default()
    };
    let e = case(&flange.display().to_string(), &tight);
    assert!(
        matches!(
            e,
            UrdfError::Mesh {
                problem: MeshProblem::TooManyTriangles { triangles: 5, .. },
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn truncated_and_corrupted_files_never_panic() {
    let text = std::fs::read_to_string(robots_dir().join("kr6_r700.urdf")).unwrap();
    let file = robots_dir().join("kr6_r700.urdf");
    let mut errors = 0;
    for cut in (0..text.len()).step_by(37) {
        let Some(prefix) = text.get(..cut) else {
            continue;
        };
        errors += usize::from(parse_urdf(prefix, &file, &kr6_options()).is_err());
        let mut flipped = text.clone().into_bytes();
        flipped[cut] = b'"';
        if let Ok(s) = String::from_utf8(flipped) {
            let _ = parse_urdf(&s, &file, &kr6_options());
        }
    }
    assert!(errors > 50, "{errors}");
}
