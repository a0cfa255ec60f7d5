//! Bad model input: every mistake is a typed error naming the joint or body and the line.

use poincare_multibody::{MultibodyError, known_joint_kinds, parse_model};

/// A valid two-body chain; the tests break one thing at a time.
const GOOD: &str = r#"gravity = [0, 0, "-g"]

[[joints]]
number = 1
kind = "revolute"
q = ["a"]
p = ["wa"]

[[joints]]
number = 2
kind = "custom"
H = [[0], [1], [0], [0], [0], [0]]
q = ["b"]
p = ["wb"]

[[bodies]]
number = 1
mass = "m1"
com = [0, 0, "-l/2"]
inertia = ["I1", "I1", "J1"]
outboard = [{ joint = 2, location = [0, 0, "-l"] }]

[[bodies]]
number = 2
mass = "m2"
com = [0, 0, "-l/2"]

[tree]
chains = [[[1, 1], [2, 2]]]
"#;

fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .map(|i| i + 1)
        .unwrap_or_else(|| panic!("`{needle}` not in text"))
}

fn err(text: &str) -> MultibodyError {
    match parse_model(text) {
        Ok(_) => panic!("model accepted:\n{text}"),
        Err(e) => e,
    }
}

#[test]
fn the_base_model_is_valid() {
    let (sys, _) = parse_model(GOOD).unwrap();
    assert_eq!(sys.q().len(), 2);
}

#[test]
fn unknown_body_in_tree() {
    let text = GOOD.replace("[[1, 1], [2, 2]]", "[[1, 1], [2, 9]]");
    let e = err(&text);
    assert_eq!(e.innermost(), &MultibodyError::UnknownBody { body: 9 });
    assert_eq!(e.line(), Some(line_of(&text, "[tree]")));
    assert!(e.to_string().contains("unknown body 9"), "{e}");
}

#[test]
fn unknown_joint_in_tree() {
    let e = err(&GOOD.replace("[[1, 1], [2, 2]]", "[[1, 1], [7, 2]]"));
    assert_eq!(e.innermost(), &MultibodyError::UnknownJoint { joint: 7 });
}

#[test]
fn a_cycle_is_refused() {
    let text = GOOD.replace("chains = [[[1, 1], [2, 2]]]", "chains = [[[1, 1], [2, 2], [1, 1]]]");
    assert_eq!(err(&text).innermost(), &MultibodyError::Cycle { body: 1 });
    // Two chains that attach a body in conflicting ways.
    let text = GOOD.replace("chains = [[[1, 1], [2, 2]]]", "chains = [[[1, 1], [2, 2]], [[2, 2], [1, 1]]]");
    assert!(matches!(err(&text).innermost(), MultibodyError::TreeConflict { body: 2, .. }));
}

#[test]
fn a_disconnected_body_names_its_line() {
    let text = GOOD.replace("[tree]", "[[bodies]]\nnumber = 3\nmass = \"m3\"\n\n[tree]");
    let e = err(&text);
    assert_eq!(e.innermost(), &MultibodyError::Disconnected { body: 3 });
    assert_eq!(e.line(), Some(line_of(&text, "number = 3") - 1));
}

#[test]
fn h_of_the_wrong_shape_or_rank() {
    let text = GOOD.replace("H = [[0], [1], [0], [0], [0], [0]]", "H = [[0], [1], [0], [0], [0]]");
    let e = err(&text);
    assert_eq!(e.innermost(), &MultibodyError::JointMapRows { joint: 2, rows: 5 });
    assert_eq!(e.line(), Some(line_of(&text, "number = 2") - 1));
    let text = GOOD
        .replace(
            "H = [[0], [1], [0], [0], [0], [0]]",
            "H = [[0, 0], [1, \"2*k/k\"], [0, 0], [0, 0], [0, 0], [0, 0]]",
        )
        .replace("q = [\"b\"]", "q = [\"b\", \"c\"]")
        .replace("p = [\"wb\"]", "p = [\"wb\", \"wc\"]");
    let e = err(&text);
    assert_eq!(e.innermost(), &MultibodyError::JointMapRank { joint: 2, simple: 1, rank: 1, expected: 2 });
}

#[test]
fn r_q_p_lengths_that_disagree() {
    let text = GOOD.replace("q = [\"b\"]", "q = [\"b\", \"c\"]");
    let e = err(&text);
    assert!(matches!(e.innermost(), MultibodyError::JointDimensions { joint: 2, .. }), "{e}");
    assert!(e.to_string().contains("q has 2 names"), "{e}");
    let text = GOOD.replace("kind = \"custom\"", "kind = \"custom\"\nr = [2]");
    assert!(matches!(err(&text).innermost(), MultibodyError::JointDimensions { joint: 2, .. }));
}

#[test]
fn non_symmetric_inertia() {
    let text = GOOD.replace(
        "inertia = [\"I1\", \"I1\", \"J1\"]",
        "inertia = [[\"I1\", \"c\", 0], [0, \"I1\", 0], [0, 0, \"J1\"]]",
    );
    let e = err(&text);
    assert_eq!(e.innermost(), &MultibodyError::NotSymmetric { body: 1, what: "inertia", i: 0, j: 1 });
    assert_eq!(e.line(), Some(line_of(&text, "mass = \"m1\"") - 2));
}

#[test]
fn unknown_joint_kind_lists_the_known_ones() {
    let text = GOOD.replace("kind = \"revolute\"", "kind = \"revolut\"");
    let e = err(&text);
    let MultibodyError::UnknownJointKind { joint, kind, known } = e.innermost() else { panic!("{e}") };
    assert_eq!((*joint, kind.as_str()), (1, "revolut"));
    let list: Vec<&str> = known.split(", ").collect();
    let mut sorted = list.clone();
    sorted.sort_unstable();
    assert_eq!(list, sorted);
    for k in ["custom", "cylindrical", "free", "planar", "prismatic", "revolute", "spherical", "universal"] {
        assert!(list.contains(&k) && known_joint_kinds().contains(&k), "{k} missing from {known}");
    }
    assert_eq!(e.line(), Some(line_of(&text, "number = 1") - 1));
}

#[test]
fn bad_expressions_keys_and_syntax_name_the_line() {
    let text = GOOD.replace("mass = \"m2\"", "mass = \"m2 +* 3\"");
    let e = err(&text);
    assert!(matches!(e, MultibodyError::Expression { .. }), "{e}");
    assert_eq!(e.line(), Some(line_of(&text, "m2 +* 3")));
    let text = GOOD.replace("mass = \"m2\"", "mas = \"m2\"");
    let e = err(&text);
    assert_eq!(e.line(), Some(line_of(&text, "mas =")));
    assert!(e.to_string().contains("unknown key `mas`"), "{e}");
    let text = GOOD.replace("[tree]", "[tree");
    let e = err(&text);
    // The TOML parser's error is the source; the message is its first line, located.
    let MultibodyError::Toml { source, .. } = &e else { panic!("not a TOML error: {e}") };
    assert_eq!(e.to_string(), format!("line {}: {}", line_of(&text, "[tree"), source.message()));
    let chained = std::error::Error::source(&e).and_then(|s| s.downcast_ref::<Box<toml::de::Error>>());
    assert_eq!(chained.map(|s| s.message()), Some(source.message()));
    assert_eq!(e.line(), Some(line_of(&text, "[tree")));
}

#[test]
fn a_ragged_matrix_names_the_parameter_and_its_line() {
    // Rows of different lengths are refused where the file gives them, with both lengths.
    let text = GOOD.replace("H = [[0], [1], [0], [0], [0], [0]]", "H = [[0], [1, 0], [0], [0], [0], [0]]");
    let e = err(&text);
    assert_eq!(
        e.to_string(),
        format!("line {}: H: rows of different lengths (1 and 2)", line_of(&text, "H = "))
    );
    assert!(matches!(e, MultibodyError::Syntax { .. }), "{e:?}");
    let text = format!("{GOOD}\n[[constraints]]\npfaffian = [[1, 0], [1]]\n");
    let e = err(&text);
    assert_eq!(
        e.to_string(),
        format!("line {}: pfaffian: rows of different lengths (2 and 1)", line_of(&text, "pfaffian = "))
    );
}

#[test]
fn an_inertia_that_is_not_3x3_is_refused_at_its_line() {
    let text = GOOD.replace("inertia = [\"I1\", \"I1\", \"J1\"]", "inertia = [[1, 0], [0, 1]]");
    let e = err(&text);
    assert_eq!(e.to_string(), format!("line {}: inertia must be 3x3", line_of(&text, "inertia = ")));
}

#[test]
fn a_joint_matrix_given_in_code_is_the_joint_map() {
    let h = poincare_cas::Matrix::column(&[0, 1, 0, 0, 0, 0].map(poincare_cas::Expr::int));
    let params = poincare_multibody::JointParams::new(2, &["b"], &["wb"]).with_matrix("H", h.clone());
    let j = poincare_multibody::joint_kind("custom", 2).unwrap().build(&params).unwrap();
    assert_eq!(j.h(), h);
    // A vector where a matrix belongs names the joint, its kind and the parameter.
    let params = poincare_multibody::JointParams::new(2, &["b"], &["wb"])
        .with_vector("H", &[poincare_cas::Expr::one()]);
    let e = poincare_multibody::joint_kind("custom", 2).unwrap().build(&params).unwrap_err();
    assert_eq!(e.to_string(), "joint 2 (custom): parameter `H`: expected a list of rows");
}

#[test]
fn a_joint_parameter_typo_is_refused() {
    let text = GOOD.replace("kind = \"revolute\"", "kind = \"revolute\"\naxes = [0, 0, 1]");
    assert!(matches!(err(&text).innermost(), MultibodyError::JointParameter { joint: 1, .. }));
}

#[test]
fn a_joint_that_is_not_simple_must_be_compound() {
    // Rotations about x and y as one simple joint: the body twist leaves the span of H.
    let text = GOOD
        .replace("H = [[0], [1], [0], [0], [0], [0]]", "H = [[1, 0], [0, 1], [0, 0], [0, 0], [0, 0], [0, 0]]")
        .replace("q = [\"b\"]", "q = [\"b\", \"c\"]")
        .replace("p = [\"wb\"]", "p = [\"wb\", \"wc\"]");
    let e = err(&text);
    assert_eq!(e.innermost(), &MultibodyError::NotSimple { joint: 2, simple: 1 });
    assert_eq!(e.line(), Some(line_of(&text, "number = 2") - 1));
}

#[test]
fn repeated_names_and_bad_forces() {
    let e = err(&GOOD.replace("q = [\"b\"]", "q = [\"a\"]"));
    assert!(matches!(e.innermost(), MultibodyError::BadName { .. }), "{e}");
    let e = err(&format!("{GOOD}\n[[forces]]\nnode = 42\nwrench = [0, 0, 0, 0, 0, 1]\n"));
    assert_eq!(e.innermost(), &MultibodyError::UnknownNode { node: 42 });
    let e = err(&format!("{GOOD}\n[[forces]]\njoint = 2\nvalues = [\"u1\", \"u2\"]\n"));
    assert!(matches!(e.innermost(), MultibodyError::Force { index: 1, .. }), "{e}");
}

/// The chain with a terminal node 3 at body 2's centre of mass.
fn with_node(force: &str) -> String {
    let text = GOOD.replace(
        "number = 2\nmass = \"m2\"\ncom = [0, 0, \"-l/2\"]",
        "number = 2\nmass = \"m2\"\ncom = [0, 0, \"-l/2\"]\noutboard = [{ joint = 3, location = [0, 0, \"-l/2\"] }]",
    );
    format!("{text}\n[[forces]]\nnode = 3\n{force}\n")
}

#[test]
fn a_base_frame_wrench_at_the_com_is_gravity() {
    use poincare_cas::Expr;
    use poincare_multibody::create_model_sim;
    // Body 2's weight as a force along the base z axis, with the node's height as a name.
    let text = with_node(
        "frame = \"base\"\nposition_names = [\"x3\", \"y3\", \"z3\"]\nwrench = [0, 0, 0, 0, 0, \"-m2*g + 0*z3\"]",
    )
    .replace("gravity = [0, 0, \"-g\"]", "");
    let (sys, _) = parse_model(&text).unwrap();
    let forced = create_model_sim(&sys).unwrap();
    let weight = GOOD.replace("mass = \"m1\"", "mass = 0");
    let (sys, _) = parse_model(&weight).unwrap();
    let heavy = create_model_sim(&sys).unwrap();
    let at = [
        ("a", 0.3),
        ("b", -0.7),
        ("wa", 0.2),
        ("wb", 0.5),
        ("m1", 2.0),
        ("m2", 1.5),
        ("l", 0.8),
        ("g", 9.81),
    ]
    .map(|(n, v)| (Expr::symbol(n), v));
    for (q, f) in forced.q_forces.iter().zip(&heavy.f) {
        assert!((q.eval(&at).unwrap() + f.eval(&at).unwrap()).abs() < 1e-12, "{q} vs {f}");
    }
}

#[test]
fn located_wrenches_check_their_frame_and_names() {
    let text = with_node("frame = \"world\"\nwrench = [0, 0, 0, 0, 0, 1]");
    let e = err(&text);
    assert!(e.to_string().contains("unknown frame `world` (known: base, node)"), "{e}");
    assert_eq!(e.line(), Some(line_of(&text, "frame = ")));
    let text = with_node("position_names = [\"x3\", \"y3\"]\nwrench = [0, 0, 0, 0, 0, 1]");
    assert!(err(&text).to_string().contains("position_names must have 3 names"));
    let text = with_node(
        "position_names = [\"x3\", \"y3\", \"v\"]\nvelocity_names = [\"a1\", \"a2\", \"a3\", \"v\", \"v2\", \"v3\"]\n\
         wrench = [0, 0, 0, 0, 0, 1]",
    );
    let e = err(&text);
    assert!(matches!(e.innermost(), MultibodyError::BadName { .. }), "{e}");
    assert_eq!(e.line(), Some(line_of(&text, "node = 3") - 1));
    let text = with_node("position_names = [\"x3\", \"y3\", \"b\"]\nwrench = [0, 0, 0, 0, 0, \"b\"]");
    let e = err(&text);
    assert!(e.to_string().contains("is a coordinate or quasi-velocity"), "{e}");
    assert_eq!(e.line(), Some(line_of(&text, "node = 3") - 1));
    let text = with_node("frame = \"base\"\nwrench = [0, 0, 0, 0, 0, 1]").replace("node = 3", "node = 42");
    let e = err(&text);
    assert_eq!(e.innermost(), &MultibodyError::UnknownNode { node: 42 });
    assert_eq!(e.line(), Some(line_of(&text, "node = 42") - 1));
    let text = format!("{GOOD}\n[[forces]]\njoint = 2\nvalues = [\"u\"]\nframe = \"base\"\n");
    assert!(err(&text).to_string().contains("`frame` belongs to a wrench at a node"));
}

#[test]
fn non_finite_body_data_is_refused_at_its_line() {
    for (from, to, what) in [
        (r#"mass = "m1""#, r#"mass = "nan""#, "the mass"),
        (r#"inertia = ["I1", "I1", "J1"]"#, r#"inertia = ["I1", "inf", "J1"]"#, "the inertia"),
        (r#"com = [0, 0, "-l/2"]"#, r#"com = [0, "nan*l", "-l/2"]"#, "the centre of mass"),
        (r#"location = [0, 0, "-l"]"#, r#"location = [0, 0, "-inf"]"#, "the placement of joint or node 2"),
    ] {
        let text = GOOD.replacen(from, to, 1);
        let e = err(&text);
        assert!(matches!(e.innermost(), MultibodyError::BodyData { body: 1, .. }), "{e}");
        assert!(e.to_string().contains(what), "{e}");
        assert_eq!(e.line(), Some(line_of(&text, "[[bodies]]")), "{e}");
    }
}

#[test]
fn an_orientation_must_be_a_rotation() {
    for (r, why) in [
        ("[[0, 0, 0], [0, 0, 0], [0, 0, 0]]", "orthonormal"),
        ("[[1, 0, 0], [0, 1, 0], [0, 0, -1]]", "reflection"),
        ("[[2, 0, 0], [0, 1, 0], [0, 0, 1]]", "orthonormal"),
    ] {
        let text = GOOD.replace(
            r#"location = [0, 0, "-l"] }"#,
            &format!(r#"location = [0, 0, "-l"], orientation = {r} }}"#),
        );
        let e = err(&text);
        assert!(e.to_string().contains("not a rotation") && e.to_string().contains(why), "{e}");
    }
    // A rotation typed with six digits is accepted.
    let text = GOOD.replace(
        r#"location = [0, 0, "-l"] }"#,
        r#"location = [0, 0, "-l"], orientation = [[0.866025, -0.5, 0], [0.5, 0.866025, 0], [0, 0, 1]] }"#,
    );
    parse_model(&text).unwrap();
}

#[test]
fn a_universal_joint_with_parallel_axes_is_refused() {
    let text = GOOD.replacen(
        r#"kind = "revolute"
q = ["a"]
p = ["wa"]"#,
        r#"kind = "universal"
axis1 = [1, 0, 0]
axis2 = ["-2*l", 0, 0]
q = ["a", "c"]
p = ["wa", "wc"]"#,
        1,
    );
    let e = err(&text);
    assert!(matches!(e.innermost(), MultibodyError::JointParameter { joint: 1, .. }), "{e}");
    assert!(e.to_string().contains("parallel"), "{e}");
    assert_eq!(e.line(), Some(line_of(&text, "[[joints]]")));
}

#[test]
fn a_pfaffian_row_must_span_every_quasi_velocity() {
    let e = err(&format!("{GOOD}\n[[constraints]]\npfaffian = [[1, 0, 3]]\n"));
    assert!(matches!(e.innermost(), MultibodyError::Constraint { .. }), "{e}");
    assert!(e.to_string().contains("3 entries") && e.to_string().contains("2 quasi-velocities"), "{e}");
    // Built in code, the error names the constraint by its number.
    let (sys, _) = parse_model(GOOD).unwrap();
    let mut b = poincare_multibody::MultibodySystem::builder().gravity(sys.gravity());
    for &k in sys.body_order() {
        b = b.joint(sys.joint(k).unwrap().clone()).body(sys.body(k).unwrap().clone());
    }
    let wide = poincare_cas::Matrix::row(&[poincare_cas::Expr::one(); 3]);
    let b = b
        .chain(&[(1, 1), (2, 2)])
        .constraint(poincare_multibody::Constraint::Holonomic(vec![poincare_cas::Expr::symbol("a")]))
        .constraint(poincare_multibody::Constraint::Pfaffian(wide));
    let e = b.build().unwrap_err();
    assert_eq!(
        e,
        MultibodyError::Constraint {
            detail: "constraint 2: a Pfaffian row has 3 entries, the system has 2 quasi-velocities".into()
        }
    );
}

#[test]
fn a_parameter_cannot_be_a_coordinate() {
    let text = format!("parameters = [\"m1\", \"b\"]\n{GOOD}");
    let e = err(&text);
    assert!(e.to_string().contains("`b`") && e.to_string().contains("parameter"), "{e}");
    assert_eq!(e.line(), Some(line_of(&text, "number = 2") - 1));
}

#[test]
fn errors_in_large_files_name_the_right_line() {
    // 3000 bodies in a chain and a typo in the last one: found, at its line.
    let n = 3000;
    let mut text = String::new();
    for i in 1..=n {
        text += &format!("[[joints]]\nnumber = {i}\nkind = \"revolute\"\nq = [\"q{i}\"]\np = [\"w{i}\"]\n");
    }
    for i in 1..=n {
        let key = if i == n { "masss" } else { "mass" };
        let out = if i < n {
            format!("outboard = [{{ joint = {}, location = [0, 0, 1] }}]\n", i + 1)
        } else {
            String::new()
        };
        text += &format!("[[bodies]]\nnumber = {i}\n{key} = \"m\"\n{out}");
    }
    let chain: Vec<String> = (1..=n).map(|i| format!("[{i}, {i}]")).collect();
    text += &format!("[tree]\nchains = [[{}]]\n", chain.join(", "));
    let e = err(&text);
    assert_eq!(e.line(), Some(line_of(&text, "masss")), "{e}");
}
