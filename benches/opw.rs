//! OPW benchmarks (issue 21), seeded inputs. Target: all eight OPW branches ≤ 1 µs per
//! pose (the KUKA KR6 R700 read from tests/data/robots/kr6_r700.urdf, through its base
//! and tip frames); the general chain's FK next to the DH FK of the same UR10.

use std::hint::black_box;
use std::path::Path;

use celldesign::kinematics::*;
use celldesign::math::{Joints, Matrix3, Vector3};
use celldesign::model::RobotModel;
use celldesign::robot_desc::{LoadOptions, load_urdf};
use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const N: usize = 256;

fn configs(seed: u64) -> Vec<Joints> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..N)
        .map(|_| {
            std::array::from_fn(|_| rng.random_range(-std::f64::consts::PI..std::f64::consts::PI))
        })
        .collect()
}

fn kr6() -> (Chain, OpwIk) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/robots");
    let options = LoadOptions {
        package_dirs: vec![dir.clone()],
        ..LoadOptions::default()
    };
    let Ok(d) = load_urdf(&dir.join("kr6_r700.urdf"), &options) else {
        panic!("tests/data/robots/kr6_r700.urdf does not load");
    };
    let ChainClass::Opw(fit) = classify_chain(&d.chain, &ClassifyTolerances::default()) else {
        panic!("kr6_r700 is not OPW");
    };
    (d.chain, fit.ik)
}

fn bench_opw(c: &mut Criterion) {
    let (chain, ik) = kr6();
    let targets: Vec<(Matrix3<f64>, Vector3<f64>)> =
        configs(7).iter().map(|q| chain_rt(&chain, q)).collect();
    let mut i = 0;
    c.bench_function("opw/solve_all_branches", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            let (r, p) = &targets[i];
            black_box(ik.solve_rt(black_box(r), black_box(p), 0.0))
        })
    });
    let qs = configs(8);
    c.bench_function("chain/fk_rt_kr6", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            black_box(chain_rt(&chain, black_box(&qs[i])))
        })
    });
    let model = RobotModel::ur10();
    let ur_chain = Chain::from_dh(&model.dh);
    c.bench_function("chain/fk_rt_ur10", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            black_box(chain_rt(&ur_chain, black_box(&qs[i])))
        })
    });
    c.bench_function("chain/classify_kr6", |b| {
        b.iter(|| {
            black_box(classify_chain(
                black_box(&chain),
                &ClassifyTolerances::default(),
            ))
        })
    });
}

criterion_group!(benches, bench_opw);
criterion_main!(benches);
