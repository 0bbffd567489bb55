//! Command-line behaviour: output formats, exit codes, error messages.

use crate::common::{json_output, stewart, write};
use predicates::prelude::*;

#[test]
fn ik_table1_json_gives_six_equal_lengths() {
    let v = json_output(stewart().args([
        "ik",
        "--preset",
        "table1",
        "--pose",
        "0,0,70,0,0,0",
        "--json",
    ]));
    assert_eq!(v["model"], "stewart");
    assert_eq!(v["reachable"], true);
    let l: Vec<f64> = v["struts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["length"].as_f64().unwrap())
        .collect();
    assert_eq!(l.len(), 6);
    for x in &l {
        assert!((x - l[0]).abs() < 1e-12, "{l:?}");
    }
    assert!(v["struts"][0]["base_joint"].as_array().unwrap().len() == 3);
}

#[test]
fn ik_text_table_and_negative_values_after_a_space() {
    stewart()
        .args(["ik", "--preset", "table1", "--pose", "-3,2,70,0,0,0"])
        .assert()
        .success()
        .stdout(predicate::str::contains("reachable: yes").and(predicate::str::contains("length")));
}

#[test]
fn ik_guideway_json_reports_s_and_both_roots() {
    let v = json_output(stewart().args([
        "ik",
        "--preset",
        "table2",
        "--pose",
        "0,0,100,5,0,0",
        "--json",
    ]));
    assert_eq!(v["model"], "guideway");
    assert!(v["struts"][0]["s"].is_number());
    assert_eq!(v["struts"][0]["s_roots"].as_array().unwrap().len(), 2);
}

#[test]
fn unreachable_pose_is_a_result_not_an_error() {
    let v = json_output(stewart().args([
        "ik",
        "--preset",
        "table2",
        "--pose",
        "0,0,400,0,0,0",
        "--json",
    ]));
    assert_eq!(v["reachable"], false);
    assert!(v["struts"][0]["s"].is_null());
}

#[test]
fn design_file_with_explicit_joints() {
    let p = write(
        "explicit.yaml",
        "model: stewart\nbase_joints: [[48.3,-12.9,0],[48.3,12.9,0],[-12.9,48.3,0],[-35.4,35.4,0],[-35.4,-35.4,0],[-12.9,-48.3,0]]\n\
         platform_joints: [[17.7,-17.7,-10],[17.7,17.7,-10],[6.5,24.1,-10],[-24.1,6.5,-10],[-24.1,-6.5,-10],[6.5,-24.1,-10]]\nlmin: 50\nlmax: 90\n",
    );
    stewart()
        .args([
            "ik",
            "--design",
            p.to_str().unwrap(),
            "--pose",
            "0,0,70,0,0,0",
            "--json",
        ])
        .assert()
        .success()
        .stdout(predicate::str::contains("\"reachable\": true"));
}

/// `stewart ik --design <path>` on a bad design file: checks exit code 2
/// and returns the message after the `error: <file>: ` prefix.
fn design_error(path: &std::path::Path) -> String {
    let out = stewart()
        .args([
            "ik",
            "--design",
            path.to_str().unwrap(),
            "--pose",
            "0,0,70,0,0,0",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    let msg = err
        .split_once(": ")
        .map(|x| x.1)
        .unwrap()
        .split_once(": ")
        .unwrap()
        .1;
    msg.to_string()
}

#[test]
fn unknown_key_exits_2_naming_key_and_line() {
    let p = write("unknown.yaml", "model: stewart\nr1: 50\nradius2: 25\n");
    let msg = design_error(&p);
    insta::assert_snapshot!("unknown_key", msg.trim());
}

#[test]
fn bad_value_exits_2_naming_field_value_and_range() {
    let p = write(
        "bad.yaml",
        "model: stewart\nr1: 50\nr2: 25\nphi_deg: 30\ntheta_deg: 30\nlmin: 95\nlmax: 90\npsi_deg: 45\nl_tool: 10\n",
    );
    let msg = design_error(&p);
    insta::assert_snapshot!("lmin_above_lmax", msg.trim());
}

#[test]
fn negative_radius_and_wrong_joint_count_are_named() {
    let p = write(
        "neg.yaml",
        "model: stewart\nr1: -5\nr2: 25\nphi_deg: 30\ntheta_deg: 30\nlmin: 50\nlmax: 90\npsi_deg: 45\nl_tool: 10\n",
    );
    stewart()
        .args([
            "ik",
            "--design",
            p.to_str().unwrap(),
            "--pose",
            "0,0,70,0,0,0",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "line 2: invalid value for `r1`: -5 (allowed: a number > 0 and at most 1e9)",
        ));
    let q = write("count.yaml", "model: stewart\nbase_joints: [[1,0,0],[0,1,0]]\nplatform_joints: [[1,0,0]]\nlmin: 1\nlmax: 2\n");
    stewart()
        .args([
            "ik",
            "--design",
            q.to_str().unwrap(),
            "--pose",
            "0,0,1,0,0,0",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "`base_joints`: 2 joints (allowed: exactly 6)",
        ));
}

#[test]
fn malformed_pose_exits_2() {
    stewart()
        .args(["ik", "--preset", "table1", "--pose", "0,0,seventy,0,0,0"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("`--pose`").and(predicate::str::contains("seventy")));
    stewart()
        .args(["ik", "--preset", "table1", "--pose", "0,0,70"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("exactly 6"));
    stewart()
        .args(["ik", "--preset", "table9", "--pose", "0,0,70,0,0,0"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("table1, table2"));
}
