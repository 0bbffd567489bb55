//! Agreement of the closed-form segment distance with the Clarabel reference
//! solver on 100 000 seeded random pairs spread over eight families of
//! configurations, plus checks that the closed form is a true minimum.

use nalgebra::{Rotation3, Vector3};
use stewart::constraints::distance::{closest_params, segment_distance, ClarabelDistance};
use stewart::rng::SplitMix64;

/// Pairs per family; eight families make 100 000 pairs.
const PAIRS_PER_FAMILY: usize = 12_500;
/// Allowed |closed form − Clarabel| on the distance.
const AGREEMENT_TOL: f64 = 1e-9;
/// Slack for "the closed form is not above a sampled distance".
const MINIMUM_TOL: f64 = 1e-12;

/// Draws the families need, on top of the crate's seeded generator.
trait Draws {
    /// Log-uniform in [lo, hi].
    fn log_range(&mut self, lo: f64, hi: f64) -> f64;
    /// Uniform integer in [0, n).
    fn below(&mut self, n: u64) -> u64;
    /// Uniform point in [-1, 1)³.
    fn point(&mut self) -> Vector3<f64>;
    /// Point on the grid of multiples of 1/256 in [-1, 1]³, so that sums and
    /// small multiples stay exact.
    fn dyadic_point(&mut self) -> Vector3<f64>;
    /// Unit vector orthogonal to `d` (nonzero).
    fn orthogonal_unit(&mut self, d: &Vector3<f64>) -> Vector3<f64>;
}

impl Draws for SplitMix64 {
    fn log_range(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.uniform()).exp()
    }

    fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n
    }

    fn point(&mut self) -> Vector3<f64> {
        Vector3::new(
            self.range(-1.0, 1.0),
            self.range(-1.0, 1.0),
            self.range(-1.0, 1.0),
        )
    }

    fn dyadic_point(&mut self) -> Vector3<f64> {
        let mut c = || (self.below(513) as f64 - 256.0) / 256.0;
        Vector3::new(c(), c(), c())
    }

    fn orthogonal_unit(&mut self, d: &Vector3<f64>) -> Vector3<f64> {
        loop {
            let n = d.cross(&self.point());
            if n.norm() > 1e-3 * d.norm() {
                return n.normalize();
            }
        }
    }
}

type Pair = [Vector3<f64>; 4];

/// Randomly swap the two segments and reverse either, so no family always
/// puts its special feature on the same endpoint.
fn shuffle(rng: &mut SplitMix64, [p0, p1, q0, q1]: Pair) -> Pair {
    let (p0, p1) = if rng.below(2) == 0 {
        (p0, p1)
    } else {
        (p1, p0)
    };
    let (q0, q1) = if rng.below(2) == 0 {
        (q0, q1)
    } else {
        (q1, q0)
    };
    if rng.below(2) == 0 {
        [p0, p1, q0, q1]
    } else {
        [q0, q1, p0, p1]
    }
}

fn generic(rng: &mut SplitMix64) -> Pair {
    [rng.point(), rng.point(), rng.point(), rng.point()]
}

/// Exactly parallel (dyadic data, so `v` is an exact multiple of `u`):
/// offset lines, collinear overlapping and collinear disjoint.
fn parallel(rng: &mut SplitMix64) -> Pair {
    let p0 = rng.dyadic_point();
    let mut u = rng.dyadic_point();
    if u == Vector3::zeros() {
        u.x = 0.5;
    }
    let k = [-3.0, -2.0, -1.0, -0.5, -0.25, 0.25, 0.5, 1.0, 2.0, 3.0][rng.below(10) as usize];
    let q0 = match rng.below(3) {
        0 => rng.dyadic_point(),
        // Collinear: q0 on the line of P, inside or outside the segment.
        _ => p0 + u * ((rng.below(17) as f64 - 8.0) / 4.0),
    };
    shuffle(rng, [p0, p0 + u, q0, q0 + u * k])
}

/// Angle 1e-9 between the segments, either crossing, nearly touching, or at a
/// random offset, with a random shift along the common direction.
fn nearly_parallel(rng: &mut SplitMix64) -> Pair {
    let p0 = rng.point();
    let u = rng.point();
    let axis = rng.orthogonal_unit(&u);
    let v = Rotation3::new(axis * 1e-9) * u * rng.range(0.2, 1.5);
    let anchor = p0 + u * rng.range(-0.5, 1.5);
    let offset = match rng.below(3) {
        0 => 0.0,
        1 => rng.log_range(1e-12, 1e-6),
        _ => rng.range(0.0, 1.0),
    };
    let q0 = anchor - v * rng.uniform() + rng.orthogonal_unit(&u) * offset;
    shuffle(rng, [p0, p0 + u, q0, q0 + v])
}

/// Segments constructed to intersect at P(s0) = Q(t0).
fn crossing(rng: &mut SplitMix64) -> Pair {
    let p0 = rng.point();
    let u = rng.point();
    let v = rng.point();
    let c = p0 + u * rng.uniform();
    let q0 = c - v * rng.uniform();
    shuffle(rng, [p0, p0 + u, q0, q0 + v])
}

/// An endpoint of Q lies on P (T-contact), or endpoints nearly meet.
fn touching(rng: &mut SplitMix64) -> Pair {
    let p0 = rng.point();
    let p1 = rng.point();
    let q1 = rng.point();
    let q0 = match rng.below(4) {
        0 => p0 + (p1 - p0) * rng.uniform(),
        1 => p0 + (p1 - p0) * rng.log_range(1e-12, 1e-3),
        2 => p1 + rng.orthogonal_unit(&(p1 - p0)) * rng.log_range(1e-12, 1e-6),
        _ => p0 + (p1 - p0) * rng.uniform() + rng.point() * 1e-9,
    };
    shuffle(rng, [p0, p1, q0, q1])
}

/// P is a point; sometimes on Q.
fn zero_length_one(rng: &mut SplitMix64) -> Pair {
    let q0 = rng.point();
    let q1 = rng.point();
    let p = if rng.below(3) == 0 {
        q0 + (q1 - q0) * rng.uniform()
    } else {
        rng.point()
    };
    shuffle(rng, [p, p, q0, q1])
}

/// Two points; sometimes the same one.
fn zero_length_both(rng: &mut SplitMix64) -> Pair {
    let p = rng.point();
    let q = if rng.below(4) == 0 { p } else { rng.point() };
    [p, p, q, q]
}

/// The segments share an endpoint; sometimes collinear (continuing or
/// folding back over P).
fn shared_endpoint(rng: &mut SplitMix64) -> Pair {
    let p0 = rng.point();
    let p1 = rng.point();
    let q1 = match rng.below(4) {
        0 => p1 + (p1 - p0) * rng.range(0.1, 2.0),
        1 => p1 - (p1 - p0) * rng.range(0.1, 2.0),
        _ => rng.point(),
    };
    shuffle(rng, [p0, p1, p1, q1])
}

fn point_segment_distance(x: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let d = b - a;
    let dd = d.dot(&d);
    let t = if dd > 0.0 {
        ((x - a).dot(&d) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * t - x).norm()
}

fn check_family(name: &str, seed: u64, generate: fn(&mut SplitMix64) -> Pair) {
    let mut rng = SplitMix64::new(seed);
    let reference = ClarabelDistance::new();
    let mut worst = 0.0_f64;
    let mut failures = Vec::new();
    for i in 0..PAIRS_PER_FAMILY {
        let [p0, p1, q0, q1] = generate(&mut rng);
        let d = segment_distance(&p0, &p1, &q0, &q1);
        let (s, t, d_sq) = closest_params(&p0, &p1, &q0, &q1);
        let mut problems = Vec::new();
        if !d.is_finite() || d < 0.0 {
            problems.push(format!("closed form returned {d}"));
        }
        if !(0.0..=1.0).contains(&s) || !(0.0..=1.0).contains(&t) || d_sq.sqrt() != d {
            problems.push(format!("closest_params inconsistent: ({s}, {t}, {d_sq})"));
        }
        match reference.distance(&p0, &p1, &q0, &q1) {
            Ok(d_ref) => {
                let err = (d - d_ref).abs();
                worst = worst.max(err);
                if err.is_nan() || err > AGREEMENT_TOL {
                    problems.push(format!("closed {d:e} vs Clarabel {d_ref:e} (err {err:e})"));
                }
            }
            Err(e) => problems.push(format!("Clarabel failed: {e}")),
        }
        // A true minimum: not above the distance at sampled parameters ...
        for _ in 0..4 {
            let (a, b) = (rng.uniform(), rng.uniform());
            let sampled = (p0 + (p1 - p0) * a - q0 - (q1 - q0) * b).norm();
            if d > sampled + MINIMUM_TOL {
                problems.push(format!(
                    "closed {d:e} above sample {sampled:e} at ({a}, {b})"
                ));
            }
        }
        // ... nor above the four endpoint-to-segment distances.
        for e in [
            point_segment_distance(&p0, &q0, &q1),
            point_segment_distance(&p1, &q0, &q1),
            point_segment_distance(&q0, &p0, &p1),
            point_segment_distance(&q1, &p0, &p1),
        ] {
            if d > e + MINIMUM_TOL {
                problems.push(format!("closed {d:e} above endpoint distance {e:e}"));
            }
        }
        if !problems.is_empty() {
            failures.push(format!(
                "pair {i} {:?}: {}",
                [p0, p1, q0, q1],
                problems.join("; ")
            ));
        }
    }
    println!("{name}: {PAIRS_PER_FAMILY} pairs, max |closed - Clarabel| = {worst:.3e}");
    assert!(
        failures.is_empty(),
        "{name}: {} of {PAIRS_PER_FAMILY} pairs failed, first ones:\n{}",
        failures.len(),
        failures
            .iter()
            .take(5)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
fn agreement_generic() {
    check_family("generic", 0x5EED_0001, generic);
}

#[test]
fn agreement_exactly_parallel() {
    check_family("exactly parallel", 0x5EED_0002, parallel);
}

#[test]
fn agreement_nearly_parallel() {
    check_family("nearly parallel (1e-9 rad)", 0x5EED_0003, nearly_parallel);
}

#[test]
fn agreement_crossing() {
    check_family("crossing", 0x5EED_0004, crossing);
}

#[test]
fn agreement_touching() {
    check_family("touching at an endpoint", 0x5EED_0005, touching);
}

#[test]
fn agreement_zero_length_one_side() {
    check_family("zero length, one side", 0x5EED_0006, zero_length_one);
}

#[test]
fn agreement_zero_length_both_sides() {
    check_family("zero length, both sides", 0x5EED_0007, zero_length_both);
}

#[test]
fn agreement_shared_endpoint() {
    check_family("shared endpoint", 0x5EED_0008, shared_endpoint);
}
