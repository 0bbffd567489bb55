//! `stewart ik`, `fk` (one solve or every assembly mode) and `show`.

use nalgebra::Vector3;
use serde_json::json;
use stewart::geometry::{Design, SharedEnd};
use stewart::statics::StaticsInputs;
use stewart::tasks::{self, in_cli_words};
use stewart::Result;

use super::{
    bad, load_design, load_design_file, parse_array, print_json, DesignSource, FkArgs, IkArgs,
};

fn v3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

pub fn ik(a: &IkArgs) -> Result<()> {
    let file = load_design_file(&a.source)?;
    let (name, design) = (file.name, file.design);
    if let (Some(poses), Some(out)) = (&a.poses, &a.out) {
        return super::data_files::ik_poses(a, &name, &design, file.inputs, poses, out);
    }
    let p = parse_array::<6>("pose", a.pose.as_deref().unwrap_or_default())?;
    let r = tasks::ik::pose(&design, &p).map_err(in_cli_words)?;
    if a.json {
        return ik_json(&name, &design, &p, &r);
    }
    ik_table(&name, &design, &p, &r);
    Ok(())
}

/// `ik --json`: the struts and reachability.
fn ik_json(name: &str, design: &Design, p: &[f64; 6], r: &stewart::IkResult) -> Result<()> {
    let guideway = matches!(design, Design::Guideway(_));
    let struts: Vec<_> = r
        .struts
        .iter()
        .map(|s| {
            let mut o = json!({
                "length": s.length,
                "direction": v3(&s.direction),
                "base_joint": v3(&s.base_joint),
                "platform_joint": v3(&s.platform_joint),
                "in_range": s.in_range,
            });
            if guideway {
                o["s"] = json!(s.s);
                o["s_roots"] = json!(s.s_roots.map(|(a, b)| [a, b]));
            }
            o
        })
        .collect();
    let out = json!({
        "design": name,
        "model": design.model_name(),
        "pose": {"x": p[0], "y": p[1], "z": p[2], "roll": p[3], "pitch": p[4], "yaw": p[5]},
        "reachable": r.reachable,
        "below_base_plane": r.below_base,
        "struts": struts,
    });
    print_json(&out)
}

/// `ik`'s table: one line per strut.
fn ik_table(name: &str, design: &Design, p: &[f64; 6], r: &stewart::IkResult) {
    let guideway = matches!(design, Design::Guideway(_));
    outln!(
        "{name} ({}), pose x={} y={} z={} roll={}° pitch={}° yaw={}°",
        design.model_name(),
        p[0],
        p[1],
        p[2],
        p[3],
        p[4],
        p[5]
    );
    if guideway {
        outln!(
            "{:>5} {:>12} {:>12} {:>12} {:>27} {:>27} {:>8}",
            "strut",
            "s",
            "s_low",
            "s_high",
            "slider (base joint)",
            "platform joint",
            "in range"
        );
    } else {
        outln!(
            "{:>5} {:>12} {:>27} {:>27} {:>27} {:>8}",
            "strut",
            "length",
            "direction",
            "base joint",
            "platform joint",
            "in range"
        );
    }
    let f3 = |v: &Vector3<f64>| format!("{:8.3} {:8.3} {:8.3}", v.x, v.y, v.z);
    let opt = |v: Option<f64>| {
        v.map(|x| format!("{x:12.6}"))
            .unwrap_or_else(|| format!("{:>12}", "none"))
    };
    for (i, s) in r.struts.iter().enumerate() {
        if guideway {
            outln!(
                "{:>5} {} {} {} {:>27} {:>27} {:>8}",
                i + 1,
                opt(s.s),
                opt(s.s_roots.map(|r| r.0)),
                opt(s.s_roots.map(|r| r.1)),
                f3(&s.base_joint),
                f3(&s.platform_joint),
                if s.in_range { "yes" } else { "NO" }
            );
        } else {
            outln!(
                "{:>5} {:12.6} {:>27} {:>27} {:>27} {:>8}",
                i + 1,
                s.length,
                f3(&s.direction),
                f3(&s.base_joint),
                f3(&s.platform_joint),
                if s.in_range { "yes" } else { "NO" }
            );
        }
    }
    let why = if r.below_base {
        " (a platform joint is below the base plane: the platform cannot pass through its base)"
    } else {
        ""
    };
    outln!("reachable: {}{why}", if r.reachable { "yes" } else { "no" });
}

pub fn show(src: &DesignSource, json_out: bool) -> Result<()> {
    let stewart::DesignFile {
        name,
        design,
        inputs,
    } = load_design_file(src)?;
    let home = design.home_pose();
    let axes = design.joint_axes();
    let base: Vec<[f64; 3]> = match &design {
        Design::Stewart(d) => d.base.iter().map(v3).collect(),
        Design::Guideway(d) => d.bp.iter().map(v3).collect(),
    };
    let plat: Vec<[f64; 3]> = design.platform_joints().iter().map(v3).collect();
    if json_out {
        let mut o = stewart::output::design_json::design_json(&name, &design);
        stewart::output::design_json::add_inputs(&mut o, &inputs);
        return print_json(&o);
    }
    outln!("{name} ({})", design.model_name());
    let shared = design.shared_pairs();
    if shared.is_empty() {
        outln!("layout {}", design.layout());
    } else {
        let pairs: Vec<String> = shared
            .iter()
            .map(|(i, j, e)| {
                let end = match e {
                    SharedEnd::Base => "base",
                    SharedEnd::Platform => "platform",
                };
                format!("struts {} and {} share a {end} joint", i + 1, j + 1)
            })
            .collect();
        outln!("layout {}: {}", design.layout(), pairs.join(", "));
    }
    let f3 = |v: &[f64; 3]| format!("{:9.4} {:9.4} {:9.4}", v[0], v[1], v[2]);
    let start = if matches!(design, Design::Guideway(_)) {
        "guideway start B_p"
    } else {
        "base joint"
    };
    outln!(
        "{:>5} {:>29} {:>29}",
        "joint",
        start,
        "platform joint (platform frame)"
    );
    for i in 0..6 {
        outln!("{:>5} {:>29} {:>29}", i + 1, f3(&base[i]), f3(&plat[i]));
    }
    if let Design::Guideway(d) = &design {
        outln!("guideway ends B_k:");
        for (i, b) in d.bk.iter().enumerate() {
            outln!("{:>5} {:>29}", i + 1, f3(&v3(b)));
        }
        outln!("strut length l = {}, root rule {}", d.l, d.root.name());
    }
    if let Design::Stewart(d) = &design {
        outln!("strut length range [{}, {}]", d.lmin, d.lmax);
    }
    outln!(
        "joint cone ψ = {}",
        design
            .psi_rad()
            .map(|p| format!("{}°", p.to_degrees()))
            .unwrap_or_else(|| "unlimited".into())
    );
    outln!("home pose: tool at (0, 0, {:.6}), level", home.t.z);
    outln!(
        "{:>5} {:>29} {:>29}",
        "axis",
        "base joint axis",
        "platform joint axis (platform frame)"
    );
    for i in 0..6 {
        outln!(
            "{:>5} {:>29} {:>29}",
            i + 1,
            f3(&v3(&axes.base[i])),
            f3(&v3(&axes.platform[i]))
        );
    }
    show_inputs(&inputs);
    Ok(())
}

/// The datasheet inputs of `show`, when any differs from its default.
fn show_inputs(inputs: &StaticsInputs) {
    if *inputs == StaticsInputs::default() {
        return;
    }
    let n = stewart::numbers::number;
    let v = |v: &Vector3<f64>| format!("({}, {}, {})", n(v.x), n(v.y), n(v.z));
    let unit = inputs.unit.name();
    outln!("length unit {unit}");
    match &inputs.load {
        None => outln!("load: none"),
        Some(l) => {
            let inertia = l
                .inertia_kg_m2
                .map(|m| {
                    let rows: Vec<String> = (0..3)
                        .map(|i| format!("[{}, {}, {}]", n(m[(i, 0)]), n(m[(i, 1)]), n(m[(i, 2)])))
                        .collect();
                    format!(", inertia [{}] kg·m² about it", rows.join(", "))
                })
                .unwrap_or_default();
            outln!(
                "load: {} kg at {} {unit}{inertia}, gravity {} m/s²; process force up to {} N, moment up to {} N·m",
                n(l.mass_kg),
                v(&l.com),
                v(&l.gravity_m_s2),
                n(l.force_n),
                n(l.moment_n_m)
            );
        }
    }
    let a = &inputs.actuators;
    let given: Vec<String> = [
        ("stiffness", a.stiffness_n_per_um, "N/µm"),
        ("EA", a.ea_n, "N"),
        ("max force", a.max_force_n, "N"),
        ("max speed", a.max_speed_mm_s, "mm/s"),
        ("resolution", a.resolution_um, "µm"),
    ]
    .into_iter()
    .filter_map(|(what, x, u)| x.map(|x| format!("{what} {} {u}", n(x))))
    .collect();
    if given.is_empty() {
        outln!("actuators: none given");
    } else {
        outln!("actuators: {}", given.join(", "));
    }
}

pub fn fk(a: &FkArgs) -> Result<()> {
    use stewart::fk::Prepared;
    let (name, design) = load_design(&a.source)?;
    if a.lengths_file.is_some() {
        return super::data_files::fk_lengths(a, &name, &design);
    }
    let (field, values) = match (&design, &a.lengths, &a.sliders) {
        (Design::Stewart(_), Some(l), None) => ("lengths", parse_array::<6>("lengths", l)?),
        (Design::Guideway(_), None, Some(s)) => ("sliders", parse_array::<6>("sliders", s)?),
        (Design::Stewart(_), _, _) => {
            return Err(bad(
                "model stewart needs `--lengths \"l1,...,l6\"` (and no `--sliders`)",
            ))
        }
        (Design::Guideway(_), _, _) => {
            return Err(bad(
                "model guideway needs `--sliders \"s1,...,s6\"` (and no `--lengths`)",
            ))
        }
    };
    if a.all {
        // The values first, then the reference (`--guess`).
        tasks::fk::check_joint_values(&design, &values)
            .map_err(|b| in_cli_words(b.in_list(field)))?;
        let request = tasks::fk_all::AllModesRequest {
            method: None,
            reference_deg: a
                .guess
                .as_deref()
                .map(|g| parse_array::<6>("guess", g))
                .transpose()?,
        };
        let modes = request
            .solve(&design, &values, field)
            .map_err(in_cli_words)?;
        return fk_all(&name, &modes, a.json);
    }
    tasks::fk::check_joint_values(&design, &values).map_err(|b| in_cli_words(b.in_list(field)))?;
    let (base, lengths) = tasks::fk::joint_inputs(&design, &values);
    let plan = solver_plan(a, &design)?;
    let mut prep = Prepared::new(&base, design.platform_joints(), plan.formulation)?;
    prep.set_lengths(&lengths)?;
    let r = prep.solve(&plan.guess, plan.method, &plan.settings)?;
    let p = r.pose.to_deg();
    let lengths_ok = stewart::fk::lengths_within_tolerance(&r, &lengths);
    let converged = tasks::fk::converged(&r, &lengths);
    if a.json {
        let out = json!({
            "design": name,
            "formulation": plan.formulation.name(),
            "method": plan.method.name(),
            "pose": {"x": p.x, "y": p.y, "z": p.z, "roll": p.roll, "pitch": p.pitch, "yaw": p.yaw},
            "converged": converged,
            "status": r.status.to_string(),
            "lengths_within_tolerance": lengths_ok,
            "iterations": r.iterations,
            "objective": r.objective,
            "max_length_error": r.max_length_error,
        });
        print_json(&out)?;
        return Ok(());
    }
    outln!(
        "{name}: forward kinematics with {} and {}",
        plan.formulation.name(),
        plan.method.name()
    );
    outln!(
        "pose: x={:.12} y={:.12} z={:.12} roll={:.12}° pitch={:.12}° yaw={:.12}°",
        p.x,
        p.y,
        p.z,
        p.roll,
        p.pitch,
        p.yaw
    );
    outln!(
        "status: {} after {} iterations, objective {:.3e}, max length error {:.3e}",
        r.status,
        r.iterations,
        r.objective,
        r.max_length_error
    );
    if r.converged() && !lengths_ok {
        outln!(
            "not converged by the lengths: the largest residual {:.3e} exceeds {:.1e} of the longest strut",
            r.max_length_error,
            stewart::fk::LENGTH_RESIDUAL
        );
    }
    Ok(())
}

/// The FK options of the command line (checked by [`tasks::fk::FkOptions::plan`]).
fn fk_options(a: &FkArgs) -> Result<tasks::fk::FkOptions> {
    Ok(tasks::fk::FkOptions {
        formulation: a.formulation.clone(),
        method: Some(a.method.clone()),
        guess_deg: a
            .guess
            .as_deref()
            .map(|g| parse_array::<6>("guess", g))
            .transpose()?,
        tol: a.tol,
        max_iter: a.max_iter,
    })
}

/// The formulation, method, first guess and solver settings of `fk`, in
/// the command line's words.
fn solver_plan(a: &FkArgs, design: &Design) -> Result<tasks::fk::FkPlan> {
    fk_options(a)?.plan(design).map_err(in_cli_words)
}

/// The replay options of `fk --lengths-file`.
pub fn replay_options(a: &FkArgs) -> Result<tasks::fk::ReplayOptions> {
    Ok(tasks::fk::ReplayOptions {
        fk: fk_options(a)?,
        predictor: a.predictor.clone(),
        modes_every: a.modes_every,
        margin_threshold: a.margin_threshold,
    })
}

/// `stewart fk --all`: every real assembly mode, sorted by distance to the
/// guess (or home) pose.
fn fk_all(name: &str, modes: &tasks::fk_all::AllModes, json_out: bool) -> Result<()> {
    let all = &modes.counts;
    if json_out {
        let items: Vec<_> = modes
            .modes
            .iter()
            .map(|s| {
                let p = s.pose.to_deg();
                json!({
                    "pose": {"x": p.x, "y": p.y, "z": p.z, "roll": p.roll, "pitch": p.pitch, "yaw": p.yaw},
                    "condition": if s.condition.is_finite() { json!(s.condition) } else { json!(null) },
                    "distance": s.distance,
                    "position_distance": s.position_distance,
                    "angle_distance_deg": s.angle_distance_deg,
                    "max_length_error": s.max_length_error,
                    "singular": s.singular,
                })
            })
            .collect();
        let out = json!({
            "design": name,
            "solutions": items,
            "real": all.real,
            "finite": all.finite,
            "paths": all.paths,
            "at_infinity": all.at_infinity,
            "failed": all.failed,
            "generic_count": all.generic_count,
            "design_count": all.design_count,
            "layout": modes.layout,
            "deficient": all.deficient,
            "degenerate": all.degenerate,
            "complete": all.complete,
            "complete_reason": all.complete_reason,
            "notes": all.notes,
        });
        print_json(&out)?;
        return Ok(());
    }
    match all.design_count {
        Some(n) if n < all.generic_count => outln!(
            "{name} (layout {}): {} real assembly modes; {} finite of the design's {n} for generic lengths (a general 6-6 has {}) ({} paths, {} at infinity, {} failed)",
            modes.layout, all.real, all.finite, all.generic_count, all.paths, all.at_infinity, all.failed
        ),
        _ => outln!(
            "{name}: {} real assembly modes; {} finite of the generic {} ({} paths, {} at infinity, {} failed)",
            all.real, all.finite, all.generic_count, all.paths, all.at_infinity, all.failed
        ),
    }
    if all.degenerate {
        outln!("WARNING: the design has a positive-dimensional solution set (self-motion); its poses are not isolated and are not listed");
    } else if let Some(why) = &all.complete_reason {
        outln!("WARNING: not complete, a real mode may be missing: {why}");
    }
    for n in &all.notes {
        outln!("note: {n}");
    }
    outln!(
        "{:>3} {:>12} {:>12} {:>12} {:>10} {:>10} {:>10} {:>11} {:>10} {:>8}",
        "#",
        "x",
        "y",
        "z",
        "roll°",
        "pitch°",
        "yaw°",
        "condition",
        "distance",
        "singular"
    );
    for (i, s) in modes.modes.iter().enumerate() {
        let p = s.pose.to_deg();
        outln!(
            "{:>3} {:>12.6} {:>12.6} {:>12.6} {:>10.4} {:>10.4} {:>10.4} {:>11.3e} {:>10.4} {:>8}",
            i + 1,
            p.x,
            p.y,
            p.z,
            p.roll,
            p.pitch,
            p.yaw,
            s.condition,
            s.distance,
            if s.singular { "yes" } else { "" }
        );
    }
    Ok(())
}
