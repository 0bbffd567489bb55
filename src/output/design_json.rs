//! A design's joint coordinates, home pose and joint axes as a JSON value:
//! what `stewart show --json` prints and what the Python package's
//! `Design.show()` returns.

use nalgebra::Vector3;
use serde_json::{json, Value};

use crate::geometry::{Design, SharedEnd};

fn v3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Every coordinate of `design` (named `name`): model, joints (model 1:
/// `base_joints`, `lmin`, `lmax`; model 2: `guideway_start`,
/// `guideway_end`, `l`, `root`), layout and shared joints, home pose, joint
/// axes and `psi_deg` (null: no joint limit). Lengths in the design's unit,
/// angles in degrees.
pub fn design_json(name: &str, design: &Design) -> Value {
    let home = design.home_pose();
    let axes = design.joint_axes();
    let plat: Vec<[f64; 3]> = design.platform_joints().iter().map(v3).collect();
    let mut o = json!({
        "design": name,
        "model": design.model_name(),
        "platform_joints": plat,
        "layout": design.layout(),
        "shared_joints": design.shared_pairs().iter().map(|(i, j, e)| json!({
            "struts": [i + 1, j + 1],
            "end": match e { SharedEnd::Base => "base", SharedEnd::Platform => "platform" },
        })).collect::<Vec<_>>(),
        "home_pose": {"x": home.t.x, "y": home.t.y, "z": home.t.z, "roll": 0.0, "pitch": 0.0, "yaw": 0.0},
        "base_axes": axes.base.iter().map(v3).collect::<Vec<_>>(),
        "platform_axes": axes.platform.iter().map(v3).collect::<Vec<_>>(),
    });
    match design {
        Design::Stewart(d) => {
            o["base_joints"] = json!(d.base.iter().map(v3).collect::<Vec<_>>());
            o["lmin"] = json!(d.lmin);
            o["lmax"] = json!(d.lmax);
        }
        Design::Guideway(d) => {
            o["guideway_start"] = json!(d.bp.iter().map(v3).collect::<Vec<_>>());
            o["guideway_end"] = json!(d.bk.iter().map(v3).collect::<Vec<_>>());
            o["l"] = json!(d.l);
            o["root"] = json!(d.root.name());
        }
    }
    o["psi_deg"] = json!(design.psi_rad().map(f64::to_degrees));
    o
}
