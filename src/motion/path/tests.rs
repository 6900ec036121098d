use super::*;
use crate::collision::{AlongNeed, CollisionModel, PathMemo, Scratch};
use crate::kinematics::link_frames;
use crate::math::Joints;
use rand::{Rng, SeedableRng};

#[test]
fn lever_arm_bound_covers_the_motion_of_every_frame_and_the_tcp() {
    let cell = crate::spec::default_cell();
    let col = CollisionModel::new(&cell).unwrap();
    let lever = lever_arms_m(&col);
    let tcp = cell.tool.flange_from_tcp.translation.vector;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut tightest: f64 = 0.0;
    for _ in 0..2000 {
        let q: Joints = std::array::from_fn(|_| rng.random_range(-3.2..3.2));
        let dq: Joints = std::array::from_fn(|_| rng.random_range(-0.02..0.02));
        let q2: Joints = std::array::from_fn(|i| q[i] + dq[i]);
        let (f1, f2) = (link_frames(&cell.robot, &q), link_frames(&cell.robot, &q2));
        let bound = cartesian_bound_m(&lever, &dq);
        for k in 0..7 {
            let d = (f1[k].translation.vector - f2[k].translation.vector).norm();
            assert!(d <= bound + 1e-12, "frame {k}: {d} > {bound}");
            tightest = tightest.max(d / bound);
        }
        let d =
            ((f1[6] * nalgebra::Point3::from(tcp)) - (f2[6] * nalgebra::Point3::from(tcp))).norm();
        assert!(d <= bound + 1e-12, "tcp: {d} > {bound}");
        tightest = tightest.max(d / bound);
    }
    // A bound, not a wild over-estimate.
    assert!(tightest > 0.3, "{tightest}");
}

/// The certificate measuring every pair at every check ([`CollisionModel::report`]):
/// what `SegmentCheck::check` computed before it skipped pairs, filed the same way.
fn certify_every_pair(
    col: &CollisionModel,
    lever: &[f64; 6],
    waypoints: &[Joints],
    clearance_m: f64,
    step_m: f64,
    scratch: &mut Scratch,
) -> SegmentCheck {
    let h = waypoints
        .windows(2)
        .map(|w| {
            let n = segment_intervals(lever, &w[0], &w[1], step_m);
            let d: Joints = std::array::from_fn(|i| w[1][i] - w[0][i]);
            cartesian_bound_m(lever, &d) / n as f64
        })
        .fold(0.0, f64::max);
    let mut out = SegmentCheck::new(h, 0.0, clearance_m, clearance_m);
    let mut qs = vec![(waypoints[0], PathAt::Segment { index: 0, s: 0.0 })];
    for (index, w) in waypoints.windows(2).enumerate() {
        let n = segment_intervals(lever, &w[0], &w[1], step_m);
        for k in 1..=n {
            let s = k as f64 / n as f64;
            qs.push((
                segment_sample(&w[0], &w[1], k, n),
                PathAt::Segment { index, s },
            ));
        }
    }
    let bodies = col.bodies();
    for (q, at) in qs {
        out.checks += 1;
        // Paths leave out the pairs no configuration changes (the layout checks
        // them): the reference does too, the base column's contacts kept.
        let mut rep = col.report(&q, scratch);
        rep.cell_contacts.retain(|c| {
            c.link == crate::collision::LinkId::Base
                || !col.pair_is_constant(c.link, &bodies[c.body])
        });
        rep.min_clearance =
            col.min_clearance_where(&q, scratch, |l, b| !col.pair_is_constant(l, b));
        rep.in_collision = !rep.cell_contacts.is_empty() || !rep.self_contacts.is_empty();
        out.file(&rep, at);
    }
    out.tidy();
    out
}

/// The certificate with every clearance rounded to the nanometre.
fn to_nm(c: &SegmentCheck) -> SegmentCheck {
    let nm = |x: &mut f64| *x = (*x * 1e9).round() / 1e9;
    let mut c = c.clone();
    if let Some(l) = &mut c.min_clearance {
        nm(&mut l.pair.clearance_m);
    }
    if let Some(l) = &mut c.min_self_clearance {
        nm(&mut l.pair.clearance_m);
    }
    if let Some(l) = &mut c.first_contact {
        match &mut l.pair {
            ContactPair::Cell(p) => nm(&mut p.clearance_m),
            ContactPair::Links(p) => nm(&mut p.clearance_m),
        }
    }
    c
}

#[test]
fn skipping_pairs_gives_the_certificate_of_measuring_every_pair() {
    // Random polylines through the default cell and the guard-wall cell (contacts,
    // near misses, self-collisions among them): the certificate with the memo is
    // the one that measures every pair at every check, field for field.
    let mut cells = vec![crate::spec::default_cell()];
    let wall =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/motion/guard_wall.toml");
    cells.push(crate::spec::load_cell_file(&wall).unwrap());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let (mut passed, mut failed, mut skipped, mut all) = (0, 0, 0usize, 0usize);
    for cell in &cells {
        let col = CollisionModel::new(cell).unwrap();
        let lever = lever_arms_m(&col);
        let mut scratch = Scratch::default();
        let home = cell.targets.home;
        for _ in 0..60 {
            let n = rng.random_range(2..5);
            let w: Vec<Joints> = (0..n)
                .map(|_| std::array::from_fn(|i| home[i] + rng.random_range(-1.2..1.2)))
                .collect();
            let clearance_m = rng.random_range(0.0..0.08);
            let fast = certify_polyline(
                &col,
                &lever,
                &w,
                clearance_m,
                clearance_m,
                0.01,
                &mut scratch,
            );
            let full = certify_every_pair(&col, &lever, &w, clearance_m, 0.01, &mut scratch);
            // GJK started from the last axis and from parry's start agree to far
            // below a nanometre, not to the last bit.
            assert_eq!(to_nm(&fast), to_nm(&full));
            if fast.passes() {
                passed += 1;
            } else {
                failed += 1;
            }
            let pairs =
                col.self_pairs().count() + (crate::collision::N_LINKS - 1) * col.bodies().len();
            all += 21 * pairs;
            let mut memo = PathMemo::default();
            let need = AlongNeed {
                cell_below_m: clearance_m,
                self_below_m: clearance_m,
            };
            let mut t = [0.0; 6];
            for k in 0..=20 {
                let q = segment_sample(&w[0], &w[1], k, 20);
                for (ti, (a, b)) in t.iter_mut().zip(w[0].iter().zip(&w[1])) {
                    *ti = (b - a).abs() * k as f64 / 20.0;
                }
                let _ = col.report_along(&q, &t, need, &mut memo, &mut scratch);
            }
            skipped += memo.measured();
        }
    }
    // Both verdicts occur, and along a 20-step segment the memo measures a
    // fraction of the pairs.
    assert!(passed > 5 && failed > 5, "{passed} passed, {failed} failed");
    assert!(skipped > 0 && skipped < all, "{skipped} of {all}");
}

#[test]
fn bisection_order_visits_every_check_exactly_once() {
    // Count the checks of a free segment in an empty-ish cell: N + 1 (or N when the
    // start is skipped), for many N.
    let cell = crate::spec::default_cell();
    let col = CollisionModel::new(&cell).unwrap();
    let lever = lever_arms_m(&col);
    let mut scratch = Scratch::default();
    let a = cell.targets.home;
    for k in 1..40 {
        let b: Joints = std::array::from_fn(|i| a[i] + if i == 0 { 0.01 * k as f64 } else { 0.0 });
        let n = segment_intervals(&lever, &a, &b, 0.01);
        let mut verdict = |skip_start: bool, limit: usize| {
            let mut used = 0;
            let v = segment_verdict(
                &col,
                &lever,
                &a,
                &b,
                0.0,
                0.01,
                skip_start,
                &mut used,
                limit,
                &mut scratch,
            );
            (v, used)
        };
        assert_eq!(verdict(false, usize::MAX), (Verdict::Free, n + 1), "k {k}");
        assert_eq!(verdict(true, usize::MAX).1, n);
        // A budget stops it exactly.
        assert_eq!(verdict(false, 1), (Verdict::OutOfChecks, 1));
    }
}
