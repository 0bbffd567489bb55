//! Messages in the user's words: exit status 2 and a message naming the
//! field, the value, the allowed range and, for files, the line, where a
//! parser (clap, serde, polars) or a geometry check would otherwise speak
//! for us.

use crate::common::{stewart, succeeds, tmpdir, validate_error, write, write_study, SWEEP};

/// Runs `cmd`, checks exit status 2, and returns its standard error.
fn fails(cmd: &mut assert_cmd::Command) -> String {
    let o = cmd.output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stderr).unwrap().trim().to_string()
}

#[test]
fn a_whole_number_beyond_64_bits_names_the_flag_and_its_range() {
    let big = "1180591620717411303424"; // 2^70
    let e = fails(stewart().args([
        "fk",
        "--preset",
        "table1",
        "--lengths",
        "70,70,70,70,70,70",
        "--max-iter",
        big,
    ]));
    assert_eq!(
        e,
        format!("error: invalid value for `--max-iter`: {big} (allowed: a whole number from 1 to 1000000)")
    );
    let e = fails(stewart().args([
        "workspace",
        "--preset",
        "table1",
        "--azimuths",
        &format!("-{big}"),
    ]));
    assert_eq!(
        e,
        format!("error: invalid value for `--azimuths`: -{big} (allowed: a whole number from 1 to 3600)")
    );
    // A value in range but outside the allowed one says the same range.
    let e = fails(stewart().args([
        "fk",
        "--preset",
        "table1",
        "--lengths",
        "70,70,70,70,70,70",
        "--max-iter",
        "2000000",
    ]));
    assert!(
        e.contains("`--max-iter`: 2000000 (allowed: 1 to 1000000)"),
        "{e}"
    );
}

#[test]
fn parser_type_names_do_not_reach_the_user() {
    let e = validate_error(&format!("{SWEEP}seed: 1180591620717411303424\n"));
    assert_eq!(
        e,
        "line 16: seed: invalid value: integer `1180591620717411303424`, expected a whole number from 0 to 18446744073709551615"
    );
    let e = validate_error(&format!("{SWEEP}seed: -1\n"));
    assert!(
        e.ends_with("expected a whole number from 0 to 18446744073709551615"),
        "{e}"
    );
    let e = validate_error("schema: 1\nname: x\nkind: workspace\ndesign: 5\n");
    assert!(
        e.contains("design: invalid type: integer `5`, expected a design: a mapping of its keys"),
        "{e}"
    );
    let p = write("list.yaml", "- r1: 50\n");
    let e = fails(stewart().args(["show", "--design"]).arg(&p));
    assert!(
        e.contains("expected a design: a mapping of its keys") && !e.contains("struct"),
        "{e}"
    );
    // A journal whose rows are not rows of the table.
    let d = tmpdir("journal");
    let study = write_study(&d, &SWEEP.replace("r2: [20, 25, 30]", "r2: [20]"));
    let out = d.join("out");
    succeeds(
        stewart()
            .arg("run")
            .arg(&study)
            .arg("--out")
            .arg(&out)
            .args(["--progress", "none"]),
    );
    let journal = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    let header = journal.lines().next().unwrap();
    std::fs::write(
        out.join("journal.jsonl"),
        format!("{header}\n{{\"unit\":0,\"rows\":[5]}}\n"),
    )
    .unwrap();
    let e = fails(
        stewart()
            .arg("run")
            .arg(&study)
            .arg("--out")
            .arg(&out)
            .args(["--progress", "none"]),
    );
    assert!(
        e.contains("line 2: rows of unit 0: invalid type: integer `5`, expected a row of the designs table (a mapping)"),
        "{e}"
    );
}

#[test]
fn a_ragged_csv_line_is_named_with_its_counts() {
    let p = write(
        "ragged.csv",
        "x,y,z,roll,pitch,yaw\n0,0,70,0,0,0\n1,0,70,0,0,0,9\n",
    );
    let out = tmpdir("ragged").join("out.csv");
    let e = fails(
        stewart()
            .args(["ik", "--preset", "table1", "--poses"])
            .arg(&p)
            .arg("--out")
            .arg(&out),
    );
    assert!(
        e.ends_with("ragged.csv: line 3: 7 fields, but the header (line 1) names 6 columns; every row needs one value per column"),
        "{e}"
    );
    assert!(!e.contains("truncate_ragged_lines"), "{e}");
}

#[test]
fn a_huge_radius_is_a_value_out_of_range_with_its_line() {
    let p = write("huge.yaml", "preset: table1\nr2: 1e300\n");
    let e = fails(stewart().args(["show", "--design"]).arg(&p));
    assert!(
        e.ends_with(
            "line 2: invalid value for `r2`: 1e300 (allowed: a number > 0 and at most 1e9)"
        ),
        "{e}"
    );
    let p = write("huge_joints.yaml", "preset: table1\nl_tool: -1e300\n");
    let e = fails(stewart().args(["show", "--design"]).arg(&p));
    assert!(
        e.ends_with(
            "line 2: invalid value for `l_tool`: -1e300 (allowed: a number from -1e9 to 1e9)"
        ),
        "{e}"
    );
}

#[test]
fn the_points_cap_is_said() {
    let d = tmpdir("points-cap");
    let mut text = String::with_capacity(7_000_100);
    text.push_str("x,y,z\n");
    for _ in 0..=1_000_000 {
        text.push_str("0,0,70\n");
    }
    std::fs::write(d.join("points.csv"), text).unwrap();
    let study = write_study(
        &d,
        &format!(
            "{SWEEP}required_workspace: {{shape: points, file: points.csv, theta_max_deg: 5}}\n"
        ),
    );
    let e = fails(stewart().arg("validate").arg(&study));
    assert!(
        e.contains("line 1000002: invalid value for `")
            && e.contains("more than 1000000 points (allowed: at most 1000000 points)"),
        "{e}"
    );
}

#[test]
fn a_directory_of_another_study_says_which_and_both_hashes() {
    let d = tmpdir("another-run");
    let a = write_study(&d, SWEEP.replace("r2: [20, 25, 30]", "r2: [20]").as_str());
    let out = d.join("out");
    succeeds(
        stewart()
            .arg("run")
            .arg(&a)
            .arg("--out")
            .arg(&out)
            .args(["--progress", "none"]),
    );
    let b = d.join("other.yaml");
    std::fs::write(
        &b,
        SWEEP
            .replace("r2: [20, 25, 30]", "r2: [25]")
            .replace("name: small", "name: other"),
    )
    .unwrap();
    let sha = |text: &str| {
        use sha2::Digest;
        let h = sha2::Sha256::digest(text.as_bytes());
        h.iter().map(|b| format!("{b:02x}")).collect::<String>()[..12].to_string()
    };
    let (sa, sb) = (
        sha(&std::fs::read_to_string(&a).unwrap()),
        sha(&std::fs::read_to_string(&b).unwrap()),
    );
    let e = fails(
        stewart()
            .arg("run")
            .arg(&b)
            .arg("--out")
            .arg(&out)
            .args(["--progress", "none"]),
    );
    assert!(
        e.contains(&format!(
            "holds a run of a different study file (study \"small\", sha256 {sa}…; the study file run now has sha256 {sb}…)"
        )),
        "{e}"
    );
}
