//! Benchmarks of the UR5 kinematics: the full eight-solution IK solve, the choice of the
//! nearest solution, and forward kinematics (closed form and all DH frames).
//! Target: under 500 ns per IK solve on the project's 2-core machine.

#![allow(missing_docs)] // criterion_group!/criterion_main! generate undocumented items.

use criterion::{Criterion, criterion_group, criterion_main};
use kinematics::{Joints, UrModel};
use std::hint::black_box;

/// A fixed set of configurations away from singularities, so every solve finds 8 solutions.
fn configurations() -> Vec<Joints> {
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = move || {
        // xorshift64*: deterministic, no dependency.
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    };
    let ur5 = UrModel::ur5();
    let mut out = Vec::new();
    while out.len() < 64 {
        let q: Joints = std::array::from_fn(|_| (next() * 2.0 - 1.0) * std::f64::consts::PI);
        if ur5.ik_tool0(&ur5.base_from_tool0(&q), 0.0).len() == 8 {
            out.push(q);
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    let ur5 = UrModel::ur5();
    let qs = configurations();
    let poses: Vec<_> = qs.iter().map(|q| ur5.base_from_tool0(q)).collect();

    let mut i = 0;
    c.bench_function("ik_tool0 (8 solutions)", |b| {
        b.iter(|| {
            i = (i + 1) % poses.len();
            black_box(ur5.ik_tool0(black_box(&poses[i]), 0.0))
        })
    });
    let mut i = 0;
    c.bench_function("ik_tool0 + nearest_within_limits", |b| {
        b.iter(|| {
            i = (i + 1) % poses.len();
            let result = ur5.ik_tool0(black_box(&poses[i]), 0.0);
            black_box(ur5.nearest_within_limits(&result, black_box(&qs[i])))
        })
    });
    let mut i = 0;
    c.bench_function("base_from_tool0", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(ur5.base_from_tool0(black_box(&qs[i])))
        })
    });
    let mut i = 0;
    c.bench_function("base_from_dh_frames", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(ur5.base_from_dh_frames(black_box(&qs[i])))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
