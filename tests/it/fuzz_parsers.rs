//! Fuzz-style tests, bounded for CI: arbitrary bytes and arbitrary
//! YAML-shaped documents through the design and study parsers (and the
//! study check a run does before any work) never panic; they parse or give
//! an error. (Arbitrary command lines through the CLI parser: the unit
//! tests of `src/cli`.)

use proptest::prelude::*;
use stewart::study::runner::check;
use stewart::study::{DesignSpec, Study};

/// Keys a design or study file may hold, and some it may not.
const KEYS: &[&str] = &[
    "schema",
    "name",
    "kind",
    "design",
    "preset",
    "model",
    "r1",
    "r2",
    "phi_deg",
    "theta_deg",
    "lmin",
    "lmax",
    "psi_deg",
    "l_tool",
    "d",
    "r11",
    "r12",
    "h",
    "l",
    "platform_offset_deg",
    "base_joints",
    "platform_joints",
    "guideway_start",
    "guideway_end",
    "joint_axis",
    "root",
    "sweep",
    "product",
    "zip",
    "linspace",
    "range",
    "workspace",
    "grid_step",
    "theta_max_deg",
    "theta_step_deg",
    "azimuths",
    "strut_diameter",
    "max_points",
    "spin_search_deg",
    "tilt",
    "fk_static",
    "poses",
    "track",
    "trajectories",
    "speeds",
    "period_s",
    "output",
    "formats",
    "dir",
    "pictures",
    "required_workspace",
    "shape",
    "center",
    "radius",
    "height",
    "size",
    "step",
    "search",
    "objectives",
    "minimize",
    "maximize",
    "constraints",
    "optimizer",
    "algorithm",
    "evaluations",
    "population",
    "seed",
    "reference",
    "bogus",
];

/// Scalars: ordinary and hostile numbers, names of every enum, junk.
fn scalar() -> impl Strategy<Value = String> {
    prop_oneof![
        (-1e3f64..1e3).prop_map(|v| format!("{v}")),
        prop::sample::select(vec![
            "0",
            "-0",
            "1",
            "2",
            "6",
            "50",
            "90",
            "1e308",
            "-1e308",
            "1e-320",
            ".nan",
            ".inf",
            "-.inf",
            "18446744073709551616",
            "-1",
            "1e-9",
            "table1",
            "table2",
            "track",
            "workspace",
            "fk_static",
            "track",
            "optimize",
            "stewart",
            "guideway",
            "cylinder",
            "box",
            "sphere",
            "points",
            "home-strut",
            "vertical",
            "parquet",
            "csv",
            "A",
            "B",
            "nr",
            "f3",
            "cmaes",
            "nsga2",
            "grid",
            "lmax",
            "volume",
            "\"r2 >= 5\"",
            "\"required_coverage >= 1\"",
            "~",
            "true",
            "\"\"",
            "x/y",
            "[]",
            "{}",
        ])
        .prop_map(str::to_string),
    ]
}

/// A YAML value of bounded depth: a scalar, a flow list or a block map.
fn value(depth: u32) -> BoxedStrategy<String> {
    let leaf = scalar().boxed();
    if depth == 0 {
        return leaf;
    }
    prop_oneof![
        3 => leaf,
        1 => prop::collection::vec(scalar(), 0..7).prop_map(|v| format!("[{}]", v.join(", "))),
        1 => prop::collection::vec(
            (prop::sample::select(KEYS.to_vec()), value(depth - 1)),
            1..5
        )
        .prop_map(|kv| {
            let items: Vec<String> = kv.iter().map(|(k, v)| format!("{k}: {v}")).collect();
            format!("{{{}}}", items.join(", "))
        }),
    ]
    .boxed()
}

/// A document: a block mapping of known and unknown keys.
fn document() -> impl Strategy<Value = String> {
    prop::collection::vec((prop::sample::select(KEYS.to_vec()), value(2)), 1..12).prop_map(|kv| {
        let mut s = String::new();
        for (k, v) in kv {
            s.push_str(&format!("{k}: {v}\n"));
        }
        s
    })
}

/// A study that starts right, so the parse gets past the header.
fn study_document() -> impl Strategy<Value = String> {
    (
        prop::sample::select(vec!["workspace", "fk_static", "track", "optimize"]),
        document(),
    )
        .prop_map(|(kind, rest)| {
            format!("schema: 1\nname: fuzz\nkind: {kind}\ndesign: {{preset: table1}}\n{rest}")
        })
}

/// Keys of each section, for documents that get past the unknown-key check.
const SECTIONS: &[(&str, &[&str])] = &[
    (
        "workspace",
        &[
            "grid_step",
            "theta_max_deg",
            "theta_step_deg",
            "azimuths",
            "strut_diameter",
            "max_points",
            "condition",
            "max_condition",
            "tilt",
        ],
    ),
    ("fk_static", &["poses", "formulations", "methods", "tol"]),
    (
        "track",
        &[
            "trajectories",
            "speeds",
            "period_s",
            "modes_every",
            "max_samples",
        ],
    ),
    (
        "required_workspace",
        &[
            "shape",
            "center",
            "radius",
            "height",
            "size",
            "step",
            "theta_max_deg",
            "file",
        ],
    ),
    (
        "optimizer",
        &[
            "algorithm",
            "evaluations",
            "population",
            "seed",
            "sigma0",
            "reference",
        ],
    ),
];

/// Mostly plausible numbers, sometimes anything.
fn number_or_junk() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => (0.5f64..100.0).prop_map(|v| format!("{v}")),
        2 => (1u32..40).prop_map(|v| v.to_string()),
        1 => value(1),
    ]
}

/// A study of one kind with one of its sections holding its own keys at
/// mostly plausible values, a design with random parameters, and a sweep
/// (or, for an optimisation, a search) that is sometimes wrong.
fn structured_study() -> impl Strategy<Value = String> {
    let kind = prop::sample::select(vec![
        ("workspace", "workspace"),
        ("workspace", "required_workspace"),
        ("optimize", "workspace"),
        ("optimize", "required_workspace"),
        ("optimize", "optimizer"),
        ("fk_static", "fk_static"),
        ("track", "track"),
    ]);
    kind.prop_flat_map(|(kind, name)| {
        let keys = SECTIONS.iter().find(|(n, _)| *n == name).map_or(&[][..], |s| s.1);
        let section = prop::collection::vec((prop::sample::select(keys.to_vec()), number_or_junk()), 0..4)
            .prop_map(move |kv| {
                let items: Vec<String> = kv.iter().map(|(k, v)| format!("{k}: {v}")).collect();
                format!("{name}: {{{}}}\n", items.join(", "))
            });
        let params = prop::collection::vec(
            (
                prop::sample::select(vec!["r2", "phi_deg", "theta_deg", "lmin", "lmax", "psi_deg", "l_tool"]),
                number_or_junk(),
            ),
            0..3,
        );
        let extra = if kind == "optimize" {
            prop::sample::select(vec![
                "search: {r2: [10, 40], lmax: [60, 130]}\nobjectives: [{minimize: lmax}]\nconstraints: [\"stroke_ratio <= 2\"]\n",
                "search: {r2: [10, 40], psi_deg: {choices: [40, 50]}}\nobjectives: [{minimize: r2}, {maximize: volume}]\noptimizer: {reference: [40, 0]}\n",
                "search: {r2: [40, 10]}\nobjectives: [{maximize: volume}]\n",
            ])
            .boxed()
        } else {
            prop::sample::select(vec![
                "",
                "sweep: {product: {r2: [20, 25]}}\n",
                "sweep: {product: {r2: {linspace: [20, 30, 3]}}, zip: {lmin: [45, 50], lmax: [85, 90]}}\n",
                "sweep: {product: {r2: {range: [20, 10, 1]}}}\n",
            ])
            .boxed()
        };
        (Just(kind), section, params, extra)
    })
    .prop_map(|(kind, section, params, extra)| {
        let p: Vec<String> = params.iter().map(|(k, v)| format!(", {k}: {v}")).collect();
        let preset = if kind == "track" { "track" } else { "table1" };
        // An optimizer section given above is not given twice.
        let extra = if section.starts_with("optimizer") {
            extra.replace("optimizer: {reference: [40, 0]}\n", "")
        } else {
            extra.to_string()
        };
        format!(
            "schema: 1\nname: fuzz\nkind: {kind}\ndesign: {{preset: {preset}{}}}\n{section}{extra}output: {{pictures: false}}\n",
            p.concat()
        )
    })
}

fn exercise(text: &str) {
    if let Ok(spec) = DesignSpec::from_yaml(text) {
        let _ = spec.build(Some(text));
    }
    if let Ok(study) = Study::from_yaml(text) {
        // What `validate` and `run` do before any work.
        let _ = check(&study, std::path::Path::new("/nonexistent-fuzz-dir"));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        exercise(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn yaml_shaped_documents_never_panic(doc in document()) {
        exercise(&doc);
    }

    #[test]
    fn study_shaped_documents_never_panic(doc in study_document()) {
        exercise(&doc);
    }

    #[test]
    fn structured_studies_never_panic(doc in structured_study()) {
        exercise(&doc);
    }
}

/// The structured documents reach the checks behind the parser: a good
/// share of them are valid studies (else the fuzzing above would test the
/// parser's unknown-key message only).
#[test]
fn structured_studies_reach_the_checks() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strategy = structured_study();
    let (mut ok, n) = (0, 400);
    for _ in 0..n {
        let doc = strategy.new_tree(&mut runner).unwrap().current();
        ok += Study::from_yaml(&doc).is_ok() as usize;
    }
    eprintln!("{ok} of {n} structured documents are valid studies");
    assert!(ok * 10 >= n, "{ok} of {n} documents are valid studies");
}
