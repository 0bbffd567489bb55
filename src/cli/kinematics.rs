//! `stewart ik`, `fk` (one solve or every assembly mode) and `show`.

use nalgebra::Vector3;
use serde_json::json;
use stewart::geometry::{Design, SharedEnd};
use stewart::pose::PoseDeg;
use stewart::{Error, Result};

use super::{bad, load_design, parse_array, print_json, DesignSource, FkArgs, IkArgs};

fn v3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// The largest strut-length residual of a converged solve, relative to the
/// longest strut.
const LENGTH_RESIDUAL: f64 = 1e-6;

/// Refuses a pose whose position is so far out that the kinematics would
/// compute infinities, or whose angles are beyond ±1e6 degrees (exit 2).
fn check_pose(flag: &str, p: &[f64; 6]) -> Result<()> {
    stewart::pose::check_pose_deg(p).map_err(|(name, v, allowed)| {
        Error::invalid(format!("--{flag}"), format!("{name} = {v}"), allowed)
    })
}

pub fn ik(a: &IkArgs) -> Result<()> {
    let (name, design) = load_design(&a.source)?;
    if let (Some(poses), Some(out)) = (&a.poses, &a.out) {
        return super::data_files::ik_poses(a, &name, &design, poses, out);
    }
    let p = parse_array::<6>("pose", a.pose.as_deref().unwrap_or_default())?;
    check_pose("pose", &p)?;
    let pose = PoseDeg::from_array(p).to_pose();
    let r = stewart::ik::ik(&design, &pose);
    let guideway = matches!(design, Design::Guideway(_));
    if a.json {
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
            "struts": struts,
        });
        print_json(&out)?;
        return Ok(());
    }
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
    outln!("reachable: {}", if r.reachable { "yes" } else { "no" });
    Ok(())
}

pub fn show(src: &DesignSource, json_out: bool) -> Result<()> {
    let (name, design) = load_design(src)?;
    let home = design.home_pose();
    let axes = design.joint_axes();
    let base: Vec<[f64; 3]> = match &design {
        Design::Stewart(d) => d.base.iter().map(v3).collect(),
        Design::Guideway(d) => d.bp.iter().map(v3).collect(),
    };
    let plat: Vec<[f64; 3]> = design.platform_joints().iter().map(v3).collect();
    if json_out {
        return print_json(&stewart::output::design_json::design_json(&name, &design));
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
    Ok(())
}

pub fn fk(a: &FkArgs) -> Result<()> {
    use stewart::fk::Prepared;
    let (name, design) = load_design(&a.source)?;
    if a.lengths_file.is_some() {
        let (formulation, method, guess, settings) = solver_options(a, &design)?;
        return super::data_files::fk_lengths(
            a,
            &name,
            &design,
            formulation,
            method,
            &guess,
            settings,
        );
    }
    let (base, lengths) = match (&design, &a.lengths, &a.sliders) {
        (Design::Stewart(d), Some(l), None) => {
            let v = parse_array::<6>("lengths", l)?;
            if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| **x <= 0.0) {
                return Err(bad(format!(
                    "invalid value for `--lengths`: value {} is {x} (allowed: a length > 0)",
                    i + 1
                )));
            }
            (d.base, v)
        }
        (Design::Guideway(g), None, Some(s)) => {
            let s6 = parse_array::<6>("sliders", s)?;
            if let Some((i, x)) = s6
                .iter()
                .enumerate()
                .find(|(_, x)| !(0.0..=1.0).contains(*x))
            {
                return Err(bad(format!(
                    "invalid value for `--sliders`: value {} is {} (allowed: [0, 1], the guideway from B_p to B_k)",
                    i + 1,
                    super::num(*x)
                )));
            }
            (g.slider_positions(&s6), [g.l; 6])
        }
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
    let platform = *design.platform_joints();
    if a.all {
        return fk_all(&name, &base, &platform, &lengths, &a.guess, &design, a.json);
    }
    let (formulation, method, guess, settings) = solver_options(a, &design)?;
    let mut prep = Prepared::new(&base, &platform, formulation)?;
    prep.set_lengths(&lengths)?;
    let r = prep.solve(&guess, method, &settings)?;
    let p = r.pose.to_deg();
    // Converged by the objective and by the lengths themselves: the largest
    // strut-length residual within 1e-6 of the longest strut.
    let longest = lengths.iter().copied().fold(0.0f64, f64::max).max(1.0);
    let lengths_ok = r.max_length_error <= LENGTH_RESIDUAL * longest;
    let converged = r.converged() && lengths_ok;
    if a.json {
        let out = json!({
            "design": name,
            "formulation": formulation.name(),
            "method": method.name(),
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
        formulation.name(),
        method.name()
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
            LENGTH_RESIDUAL
        );
    }
    Ok(())
}

/// The formulation, method, first guess and solver settings of `fk`.
fn solver_options(
    a: &FkArgs,
    design: &Design,
) -> Result<(
    stewart::fk::Formulation,
    stewart::fk::Method,
    stewart::pose::Pose,
    stewart::fk::FkSettings,
)> {
    use stewart::fk::{FkSettings, Formulation, Method};
    let platform = *design.platform_joints();
    let formulation = match &a.formulation {
        Some(f) => f.parse::<Formulation>().map_err(|_| {
            bad(format!(
                "invalid value for `--formulation`: {f} (allowed: f1, f2, f3, f5)"
            ))
        })?,
        None if stewart::fk::is_planar(&platform, 1e-9) => Formulation::F3,
        None => Formulation::F1,
    };
    let method = a.method.parse::<Method>().map_err(|_| {
        bad(format!(
            "invalid value for `--method`: {} (allowed: nr, nr-const, powell, hooke-jeeves, steepest, dfp)",
            a.method
        ))
    })?;
    let guess = match &a.guess {
        Some(g) => {
            let p = parse_array::<6>("guess", g)?;
            check_pose("guess", &p)?;
            PoseDeg::from_array(p).to_pose()
        }
        None => design.home_pose(),
    };
    let mut settings = FkSettings::for_method(method);
    if let Some(t) = a.tol {
        // The objective is a sum of squared scaled residuals: above 1e-6
        // (residuals of about 1e-3 of the platform size) a pose far from
        // the lengths would be called converged.
        if !(t.is_finite() && (0.0..=1e-6).contains(&t)) {
            return Err(Error::invalid("--tol", super::num(t), "0 to 1e-6"));
        }
        settings.tol = t;
    }
    if let Some(m) = a.max_iter {
        settings.max_iter = super::whole("max-iter", m, 1, 1_000_000)?;
    }
    settings.validate().map_err(|e| bad(e.to_string()))?;
    Ok((formulation, method, guess, settings))
}

/// `stewart fk --all`: every real assembly mode, sorted by distance to the
/// guess (or home) pose.
fn fk_all(
    name: &str,
    base: &[Vector3<f64>; 6],
    platform: &[Vector3<f64>; 6],
    lengths: &[f64; 6],
    guess: &Option<String>,
    design: &Design,
    json_out: bool,
) -> Result<()> {
    use stewart::fk_all::{solve_all, HomotopyOptions};
    let reference = match guess {
        Some(g) => PoseDeg::from_array(parse_array::<6>("guess", g)?).to_pose(),
        None => design.home_pose(),
    };
    let all = solve_all(base, platform, lengths, &HomotopyOptions::default())?;
    let radius = stewart::fk::platform_radius(platform);
    let mut sols: Vec<_> = all
        .solutions
        .iter()
        .map(|s| {
            let (dp, da) = stewart::fk::pose_error(&s.pose, &reference);
            let d = stewart::fk::mode_distance(&s.pose, &reference, radius);
            (d, dp, da.to_degrees(), s)
        })
        .collect();
    sols.sort_by(|a, b| a.0.total_cmp(&b.0));
    if json_out {
        let items: Vec<_> = sols
            .iter()
            .map(|(d, dp, da, s)| {
                let p = s.pose.to_deg();
                json!({
                    "pose": {"x": p.x, "y": p.y, "z": p.z, "roll": p.roll, "pitch": p.pitch, "yaw": p.yaw},
                    "condition": if s.condition.is_finite() { json!(s.condition) } else { json!(null) },
                    "distance": d,
                    "position_distance": dp,
                    "angle_distance_deg": da,
                    "max_length_error": s.max_length_error,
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
            "layout": stewart::geometry::layout_name(base, platform),
            "deficient": all.deficient,
            "degenerate": all.degenerate,
            "notes": all.notes,
        });
        print_json(&out)?;
        return Ok(());
    }
    match all.design_count {
        Some(n) if n < all.generic_count => outln!(
            "{name} (layout {}): {} real assembly modes; {} finite of the design's {n} for generic lengths (a general 6-6 has {}) ({} paths, {} at infinity, {} failed)",
            stewart::geometry::layout_name(base, platform), all.real, all.finite, all.generic_count, all.paths, all.at_infinity, all.failed
        ),
        _ => outln!(
            "{name}: {} real assembly modes; {} finite of the generic {} ({} paths, {} at infinity, {} failed)",
            all.real, all.finite, all.generic_count, all.paths, all.at_infinity, all.failed
        ),
    }
    let complete = all.design_count == Some(all.finite);
    if all.degenerate {
        outln!("WARNING: the design has a positive-dimensional solution set (self-motion); its poses are not isolated and are not listed");
    } else if all.deficient && !complete {
        outln!("note: fewer finite solutions than the generic count: the design is special, or solutions were missed");
    }
    for n in &all.notes {
        outln!("note: {n}");
    }
    outln!(
        "{:>3} {:>12} {:>12} {:>12} {:>10} {:>10} {:>10} {:>11} {:>10}",
        "#",
        "x",
        "y",
        "z",
        "roll°",
        "pitch°",
        "yaw°",
        "condition",
        "distance"
    );
    for (i, (d, _, _, s)) in sols.iter().enumerate() {
        let p = s.pose.to_deg();
        outln!(
            "{:>3} {:>12.6} {:>12.6} {:>12.6} {:>10.4} {:>10.4} {:>10.4} {:>11.3e} {:>10.4}",
            i + 1,
            p.x,
            p.y,
            p.z,
            p.roll,
            p.pitch,
            p.yaw,
            s.condition,
            d
        );
    }
    Ok(())
}
