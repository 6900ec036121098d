//! Kinematics benchmarks, seeded inputs. Targets: FK ≤ 100 ns, all analytic solutions
//! ≤ 1 µs, QP refinement median ≤ 30 µs from an analytic solution.
//!
//! What each QP case measures:
//! - `refine/polish_from_analytic`: start = an exact analytic solution. The refiner
//!   checks the residual (one FK + Jacobian) and returns: no step, no clarabel.
//! - `refine/perturbed_start`: start = solution + U(±0.01 rad) per joint, wide limits;
//!   Gauss–Newton steps whose unconstrained minimiser is feasible skip clarabel.
//! - `refine/perturbed_start_forced_qp`: same, every step solved by clarabel.
//! - `refine/limit_blocks_target`: a limit excludes the target (nearest feasible point),
//!   clarabel on every step that hits the bound.

use std::hint::black_box;

use celldesign::kinematics::*;
use celldesign::math::{Iso3, Joints, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use celldesign::model::RobotModel;
use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const N: usize = 256;

fn configs(seed: u64, range_rad: f64) -> Vec<Joints> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..N)
        .map(|_| {
            let mut q = [0.0; 6];
            for v in &mut q {
                *v = rng.random_range(-range_rad..range_rad);
            }
            q
        })
        .collect()
}

fn targets(model: &RobotModel, qs: &[Joints]) -> Vec<(Matrix3<f64>, Vector3<f64>)> {
    qs.iter().map(|q| flange_rt(model, q)).collect()
}

fn bench_fk(c: &mut Criterion) {
    let model = RobotModel::ur10();
    let qs = configs(1, std::f64::consts::PI);
    let mut i = 0;
    c.bench_function("fk/flange_rt", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            black_box(flange_rt(&model, black_box(&qs[i])))
        })
    });
    c.bench_function("fk/base_from_flange_iso", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            black_box(base_from_flange(&model, black_box(&qs[i])))
        })
    });
    c.bench_function("jacobian/flange", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            black_box(jacobian_flange(&model, black_box(&qs[i])))
        })
    });
}

fn bench_analytic(c: &mut Criterion) {
    let model = RobotModel::ur10();
    let ik = UrIk::new(&model).unwrap();
    let qs = configs(2, std::f64::consts::TAU);
    let ts = targets(&model, &qs);
    let isos: Vec<Iso3> = qs.iter().map(|q| base_from_flange(&model, q)).collect();
    let mut i = 0;
    c.bench_function("ik_analytic/all_solutions_rt", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            let (r, p) = &ts[i];
            black_box(ik.solve_rt(black_box(r), black_box(p), 0.0))
        })
    });
    c.bench_function("ik_analytic/all_solutions_iso", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            black_box(ik.solve(black_box(&isos[i]), 0.0))
        })
    });
    c.bench_function("ik_analytic/nearest_to_seed", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            let (r, p) = &ts[i];
            let sols = ik.solve_rt(r, p, 0.0);
            black_box(nearest_solution(
                &sols,
                &model.limits,
                black_box(&qs[(i + 1) % N]),
                &[1.0; 6],
            ))
        })
    });
}

fn bench_refine(c: &mut Criterion) {
    let model = RobotModel::ur10();
    let ik = UrIk::new(&model).unwrap();
    let qs = configs(3, std::f64::consts::PI);
    let ts = targets(&model, &qs);
    let starts_exact: Vec<Joints> = ts
        .iter()
        .map(|(r, p)| ik.solve_rt(r, p, 0.0).as_slice()[0].q)
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let starts_perturbed: Vec<Joints> = qs
        .iter()
        .map(|q| {
            let mut s = *q;
            for v in &mut s {
                *v += rng.random_range(-0.01..0.01);
            }
            s
        })
        .collect();
    let mut lazy = QpRefiner::new(RefineSettings::default()).unwrap();
    let mut forced = QpRefiner::new(RefineSettings {
        force_qp: true,
        ..RefineSettings::default()
    })
    .unwrap();
    let mut i = 0;
    c.bench_function("refine/polish_from_analytic", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            let (r, p) = &ts[i];
            black_box(lazy.refine_rt(&model, r, p, black_box(&starts_exact[i])))
        })
    });
    c.bench_function("refine/perturbed_start", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            let (r, p) = &ts[i];
            black_box(lazy.refine_rt(&model, r, p, black_box(&starts_perturbed[i])))
        })
    });
    c.bench_function("refine/perturbed_start_forced_qp", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            let (r, p) = &ts[i];
            black_box(forced.refine_rt(&model, r, p, black_box(&starts_perturbed[i])))
        })
    });
    // Joint 2 limited 0.1 rad short of the target's value.
    let models_blocked: Vec<RobotModel> = qs
        .iter()
        .map(|q| {
            let mut m = model.clone();
            m.limits.upper_rad[1] = q[1] - 0.1;
            m.limits.lower_rad[1] = q[1] - 0.6;
            m
        })
        .collect();
    c.bench_function("refine/limit_blocks_target", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            let (r, p) = &ts[i];
            black_box(lazy.refine_rt(&models_blocked[i], r, p, black_box(&qs[i])))
        })
    });
}

fn seed_target(xyz: [f64; 3]) -> Iso3 {
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), std::f64::consts::PI);
    Iso3::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

fn bench_numeric(c: &mut Criterion) {
    let model = RobotModel::ur10();
    let target = seed_target([0.0, -0.8, 0.405]);
    c.bench_function("ik_numeric/bfgs_pick_from_zero", |b| {
        b.iter(|| {
            black_box(ik_bfgs(
                &model,
                black_box(&target),
                &[0.0; 6],
                &BfgsSettings::default(),
            ))
        })
    });
    c.bench_function("ik_numeric/dls_pick_from_zero", |b| {
        b.iter(|| {
            black_box(ik_dls(
                &model,
                black_box(&target),
                &[0.0; 6],
                &DlsSettings::default(),
            ))
        })
    });
}

criterion_group!(
    benches,
    bench_fk,
    bench_analytic,
    bench_refine,
    bench_numeric
);
criterion_main!(benches);
