//! Completeness of `fk_all`: every real assembly mode is reported, or the
//! answer says that one may be missing. Half-turn modes of the Table 1
//! design on its axis, real double roots at singular poses, and pairs of
//! real roots 1e-5 and 1e-7 apart, each checked against an independent
//! reference: other homotopies solve slightly perturbed lengths and every
//! real mode found there is polished back at the exact lengths by this
//! file's own Newton iteration.

use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};
use stewart::fk::strut_lengths;
use stewart::fk_all::{max_length_error, solve_all, AllSolutions, HomotopyOptions, Method};
use stewart::geometry::StewartDesign;
use stewart::pose::{rot_rpy, rotation_distance, Pose, PoseDeg};
use stewart::rng::SplitMix64;

type Joints = [Vector3<f64>; 6];

fn table1() -> (Joints, Joints) {
    let d = StewartDesign::table1();
    (d.base, d.platform)
}

fn pose_deg(a: [f64; 6]) -> Pose {
    PoseDeg::from_array(a).to_pose()
}

/// Distance of poses: position plus angle times `scale`.
fn distance(a: &Pose, b: &Pose, scale: f64) -> f64 {
    (a.t - b.t).norm() + scale * rotation_distance(&a.r, &b.r)
}

/// The largest joint distance from the centroids (the solver's unit).
fn scale_of(b: &Joints, p: &Joints) -> f64 {
    let c = |v: &Joints| v.iter().sum::<Vector3<f64>>() / 6.0;
    let (cb, cp) = (c(b), c(p));
    b.iter()
        .map(|x| (x - cb).norm())
        .chain(p.iter().map(|x| (x - cp).norm()))
        .fold(0.0, f64::max)
}

/// Residuals `|t + R p_i − b_i| − q_i` and their Jacobian in `(δt, δθ)`
/// with the rotation moved on the right, `R exp([δθ]×)` (the solver moves
/// it on the left and works with squared lengths).
fn residual(b: &Joints, p: &Joints, q: &[f64; 6], pose: &Pose) -> (Vector6<f64>, Matrix6<f64>) {
    let mut r = Vector6::zeros();
    let mut j = Matrix6::zeros();
    for i in 0..6 {
        let d = pose.t + pose.r * p[i] - b[i];
        let n = d.norm();
        r[i] = n - q[i];
        let u = d / n;
        // d(R exp(θ) p)/dθ = −R [p]×, so ∂n/∂θ = −uᵀ R [p]× = (p × Rᵀu)ᵀ.
        let g = p[i].cross(&(pose.r.transpose() * u));
        for k in 0..3 {
            j[(i, k)] = u[k];
            j[(i, k + 3)] = g[k];
        }
    }
    (r, j)
}

/// Newton (least squares through the SVD, so that it also creeps up on a
/// double root) from `start`; `Some` when it meets the lengths to `1e-9`
/// of the design's size.
fn newton(b: &Joints, p: &Joints, q: &[f64; 6], start: &Pose, scale: f64) -> Option<Pose> {
    let mut pose = *start;
    for _ in 0..80 {
        let (r, j) = residual(b, p, q, &pose);
        if r.amax() < 1e-13 * scale {
            break;
        }
        let dx = j.svd(true, true).solve(&r, 1e-13).ok()?;
        pose.t -= Vector3::new(dx[0], dx[1], dx[2]);
        pose.r *= Rotation3::new(-Vector3::new(dx[3], dx[4], dx[5])).into_inner();
    }
    let svd = pose.r.svd(true, true);
    pose.r = svd.u? * svd.v_t?;
    (max_length_error(b, p, q, &pose) < 1e-9 * scale).then_some(pose)
}

/// The reference: for each of `runs` seeds, the parameter and the
/// total-degree homotopy solve the lengths perturbed by `rel` (relative,
/// random); every real mode found there is polished back at `q` by
/// [`newton`]; the union, without repeats.
fn reference(b: &Joints, p: &Joints, q: &[f64; 6], rel: f64, runs: u64) -> Vec<Pose> {
    let scale = scale_of(b, p);
    let mut out: Vec<Pose> = Vec::new();
    let mut rng = SplitMix64::new(0xAB5_0001);
    for run in 0..runs {
        for method in [Method::Parameter, Method::TotalDegree] {
            let qp: [f64; 6] = std::array::from_fn(|i| q[i] * (1.0 + rel * rng.range(-1.0, 1.0)));
            let opts = HomotopyOptions {
                method,
                seed: 1000 + run,
                ..Default::default()
            };
            for a in solve_all(b, p, &qp, &opts).unwrap().solutions {
                if let Some(m) = newton(b, p, q, &a.pose, scale) {
                    if !out.iter().any(|o| distance(o, &m, scale) < 1e-6 * scale) {
                        out.push(m);
                    }
                }
            }
        }
    }
    out
}

fn contains(res: &AllSolutions, pose: &Pose, tol: f64) -> bool {
    res.solutions
        .iter()
        .any(|a| (a.pose.t - pose.t).norm() < tol && rotation_distance(&a.pose.r, &pose.r) < tol)
}

/// Every reported mode meets the lengths and none is listed twice.
fn check_modes(b: &Joints, p: &Joints, q: &[f64; 6], res: &AllSolutions) {
    let scale = scale_of(b, p);
    assert_eq!(res.real, res.solutions.len());
    for (i, a) in res.solutions.iter().enumerate() {
        assert!(max_length_error(b, p, q, &a.pose) <= 1e-10 * scale.max(1.0));
        let o = a.pose.r.transpose() * a.pose.r - Matrix3::identity();
        assert!(o.abs().max() < 1e-12);
        for c in &res.solutions[..i] {
            assert!(
                distance(&a.pose, &c.pose, scale) > 1e-9 * scale,
                "a mode twice"
            );
        }
    }
}

/// The answer holds every mode of the reference (a double root, where
/// [`newton`] creeps, to `1e-4`), and is complete or says why not.
fn covers(res: &AllSolutions, want: &[Pose], what: &str) {
    for m in want {
        assert!(
            contains(res, m, 1e-6)
                || res
                    .solutions
                    .iter()
                    .any(|a| a.singular && contains(res, m, 1e-4)),
            "{what}: missing {:?} ({} of {} found; {:?})",
            m.to_deg(),
            res.real,
            want.len(),
            res.notes
        );
    }
    assert_eq!(res.complete, res.complete_reason.is_none(), "{what}");
}

/// Along the Table 1 design's axis (level, yaw 0, all lengths equal) the
/// modes with a half-turn are reported, with every homotopy: at z = 83.5
/// there are 16, among them the two of the issue.
#[test]
fn half_turn_modes_on_the_axis_are_reported() {
    let (b, p) = table1();
    let q = strut_lengths(&b, &p, &pose_deg([0.0, 0.0, 83.5, 0.0, 0.0, 0.0]));
    assert!(q.iter().all(|&l| (l - 79.7633154434976).abs() < 1e-9));
    let half_turns = [
        pose_deg([
            12.375087,
            -21.43428,
            42.672165,
            -65.90095,
            -27.79053,
            -161.780194,
        ]),
        pose_deg([0.0, 0.0, -22.743289, 0.0, 0.0, 180.0]),
    ];
    let want = reference(&b, &p, &q, 1e-5, 1);
    assert_eq!(want.len(), 16, "reference");
    for method in Method::ALL {
        let opts = HomotopyOptions {
            method,
            ..Default::default()
        };
        let res = solve_all(&b, &p, &q, &opts).unwrap();
        assert_eq!(res.real, 16, "{method:?}: {:?}", res.notes);
        assert!(res.complete, "{method:?}: {:?}", res.complete_reason);
        for h in &half_turns {
            assert!(contains(&res, h, 1e-5), "{method:?}: {:?}", h.to_deg());
        }
        covers(&res, &want, &format!("{method:?}"));
        check_modes(&b, &p, &q, &res);
    }
}

/// The z-scan of the issue (z = 60 … 90 mm in steps of 0.5, level, yaw 0):
/// at every height every mode of the reference is reported.
#[test]
fn axis_scan_finds_every_mode() {
    let (b, p) = table1();
    let mut incomplete = 0;
    for k in 0..=60 {
        let z = 60.0 + 0.5 * k as f64;
        let q = strut_lengths(&b, &p, &pose_deg([0.0, 0.0, z, 0.0, 0.0, 0.0]));
        let res = solve_all(&b, &p, &q, &HomotopyOptions::default()).unwrap();
        let want = reference(&b, &p, &q, 1e-5, 1);
        covers(&res, &want, &format!("z = {z}"));
        check_modes(&b, &p, &q, &res);
        incomplete += !res.complete as usize;
    }
    assert_eq!(incomplete, 0);
}

/// A real double root is a mode: the Table 1 design at the singular pose
/// (0, 0, 70, 0, 0, −90) reports it, flagged singular.
#[test]
fn singular_source_pose_is_a_singular_mode() {
    let (b, p) = table1();
    let src = pose_deg([0.0, 0.0, 70.0, 0.0, 0.0, -90.0]);
    let q = strut_lengths(&b, &p, &src);
    let res = solve_all(&b, &p, &q, &HomotopyOptions::default()).unwrap();
    check_modes(&b, &p, &q, &res);
    let m = res
        .solutions
        .iter()
        .find(|a| distance(&a.pose, &src, 1.0) < 1e-5)
        .unwrap_or_else(|| panic!("source pose missing: {:?}", res.notes));
    assert!(m.singular);
    let want = reference(&b, &p, &q, 1e-6, 2);
    covers(&res, &want, "yaw -90");
}

/// At (0, 0, 65, 0, 0, 90), a singular pose, every real mode is found:
/// the source pose and its mirror image, both double roots (the other 24
/// endpoints are far from real), and whatever the reference finds at
/// perturbed lengths.
#[test]
fn regular_modes_at_a_singular_pose_are_found() {
    let (b, p) = table1();
    let src = pose_deg([0.0, 0.0, 65.0, 0.0, 0.0, 90.0]);
    let q = strut_lengths(&b, &p, &src);
    let res = solve_all(&b, &p, &q, &HomotopyOptions::default()).unwrap();
    check_modes(&b, &p, &q, &res);
    assert!(contains(&res, &src, 1e-5), "{:?}", res.notes);
    // The mirror image in the (planar) base plane is a double root too.
    let mirror = pose_deg([0.0, 0.0, -45.0, 0.0, 0.0, 90.0]);
    assert!(contains(&res, &mirror, 1e-5), "{:?}", res.notes);
    assert!(res.solutions.iter().all(|a| a.singular));
    for rel in [1e-6, 1e-4] {
        let want = reference(&b, &p, &q, rel, 2);
        assert!(!want.is_empty());
        covers(&res, &want, "yaw 90");
    }
    assert!(res.complete, "{:?}", res.complete_reason);
}

/// A random general design.
fn random_design(seed: u64) -> (Joints, Joints) {
    let mut rng = SplitMix64::new(seed);
    let mut pt =
        |r: f64| Vector3::new(rng.range(-r, r), rng.range(-r, r), rng.range(-0.3, 0.3) * r);
    (
        std::array::from_fn(|_| pt(1.0)),
        std::array::from_fn(|_| pt(0.6)),
    )
}

/// The length Jacobian of [`residual`] with its smallest singular value.
fn sigma_min(b: &Joints, p: &Joints, pose: &Pose) -> (f64, Vector6<f64>) {
    let (_, j) = residual(b, p, &[0.0; 6], pose);
    let svd = j.svd(true, true);
    let k = svd.singular_values.imin();
    // det J changes sign at a fold: signed by the determinant.
    let s = svd.singular_values[k] * j.determinant().signum();
    (s, svd.v_t.unwrap().row(k).transpose())
}

/// Moves `pose` by `s·v` in the coordinates of [`residual`].
fn moved(pose: &Pose, v: &Vector6<f64>, s: f64) -> Pose {
    Pose {
        t: pose.t + Vector3::new(v[0], v[1], v[2]) * s,
        r: pose.r * Rotation3::new(Vector3::new(v[3], v[4], v[5]) * s).into_inner(),
    }
}

/// A singular pose of a design: along a yaw sweep from a random pose, the
/// first sign change of `det J`, bisected to rounding.
fn singular_pose(b: &Joints, p: &Joints, seed: u64) -> Option<Pose> {
    let mut rng = SplitMix64::new(seed);
    let start = Pose {
        t: Vector3::new(
            rng.range(-0.2, 0.2),
            rng.range(-0.2, 0.2),
            rng.range(0.8, 1.2),
        ),
        r: rot_rpy(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3), 0.0),
    };
    let at = |yaw: f64| Pose {
        t: start.t,
        r: Rotation3::from_axis_angle(&Vector3::z_axis(), yaw).into_inner() * start.r,
    };
    let f = |yaw: f64| sigma_min(b, p, &at(yaw)).0;
    let steps = 400;
    let mut prev = f(0.0);
    for k in 1..=steps {
        let y = std::f64::consts::PI * k as f64 / steps as f64;
        let cur = f(y);
        if prev.signum() != cur.signum() {
            let (mut lo, mut hi) = (y - std::f64::consts::PI / steps as f64, y);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if f(mid).signum() == f(lo).signum() {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            return Some(at(0.5 * (lo + hi)));
        }
        prev = cur;
    }
    None
}

/// Pairs of real roots `2ε` apart (ε = 1e-5 and 1e-7 of the design's
/// size): lengths of the pose `P_s + ε v` at a fold `P_s` (null vector
/// `v`) are also met near `P_s − ε v` (the length map is even in `ε` to
/// second order). Pairs 1e-5 apart are both reported; a 1e-7 pair is both
/// reported or one mode within `4ε` of both, flagged singular (a cluster):
/// on these folds the residual at the pair's midpoint, `½ c ε²` with the
/// curvature `c ≈ 1e-2`, is below the rounding of the squared lengths
/// (`ε_mach q²`), so double precision cannot tell the two roots apart.
#[test]
fn close_pairs_of_real_roots_are_both_reported() {
    let mut tested = 0;
    for seed in 1..=6u64 {
        let (b, p) = random_design(500 + seed);
        let Some(ps) = singular_pose(&b, &p, seed) else {
            continue;
        };
        let scale = scale_of(&b, &p);
        let (_, v) = sigma_min(&b, &p, &ps);
        for eps in [1e-5, 1e-7] {
            let plus = moved(&ps, &v, eps * scale);
            let q = strut_lengths(&b, &p, &plus);
            let minus =
                newton(&b, &p, &q, &moved(&ps, &v, -eps * scale), scale).expect("the partner root");
            let gap = distance(&plus, &minus, 1.0);
            assert!(gap > eps * scale && gap < 4.0 * eps * scale, "{gap:e}");
            let res = solve_all(&b, &p, &q, &HomotopyOptions::default()).unwrap();
            check_modes(&b, &p, &q, &res);
            let near = |m: &Pose| {
                res.solutions
                    .iter()
                    .map(|a| distance(&a.pose, m, 1.0))
                    .fold(f64::INFINITY, f64::min)
            };
            let resolved = near(&plus) < 0.1 * eps * scale && near(&minus) < 0.1 * eps * scale;
            let cluster = res.solutions.iter().any(|a| {
                a.singular
                    && distance(&a.pose, &plus, 1.0) < 4.0 * eps * scale
                    && distance(&a.pose, &minus, 1.0) < 4.0 * eps * scale
            });
            assert!(
                resolved || (eps < 1e-6 && cluster),
                "seed {seed}, ε {eps:e}: P+ at {:e}, P- at {:e}; {:?}",
                near(&plus),
                near(&minus),
                res.notes
            );
            assert!(
                res.complete,
                "seed {seed}, ε {eps:e}: {:?}",
                res.complete_reason
            );
            tested += 1;
        }
        if tested >= 4 {
            break;
        }
    }
    assert!(tested >= 4, "{tested} pairs");
}

/// Away from singularities no mode is flagged and the answer is complete.
#[test]
fn ordinary_modes_are_not_singular() {
    let (b, p) = table1();
    let q = strut_lengths(&b, &p, &pose_deg([2.0, -1.0, 72.0, 3.0, -2.0, 5.0]));
    let res = solve_all(&b, &p, &q, &HomotopyOptions::default()).unwrap();
    assert!(res.complete && res.complete_reason.is_none());
    assert!(
        res.solutions.iter().all(|a| !a.singular),
        "{:?}",
        res.solutions
    );
}
