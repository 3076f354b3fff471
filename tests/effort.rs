//! The operation counts of `pardyn ops`: repeatable, independent of the state, and showing the
//! paper's claim (the generalized-momentum Coriolis matrices cost far fewer operations than
//! Lagrange's in the Koditschek form) on pardyn's own code.

use super::common;

use common::*;
use nalgebra::Vector6;
use pardyn::effort::{generic_state, operation_table};
use pardyn::scalar::OpCounts;

/// Measured on the RCID (see BENCHMARKS.md): Lagrange/momentum = 5.94 for the totals of
/// add + mult + div of the Coriolis matrices (the paper's Maple counts give 5.43). The bar below
/// is the paper's claim with margin for changes of the code: at least 4×.
const MIN_TOTAL_RATIO: f64 = 4.0;

fn arithmetic(c: &OpCounts) -> u64 {
    c.add + c.mul + c.div
}

#[test]
fn counts_are_repeatable_and_the_same_at_every_generic_state() {
    for (name, model) in models() {
        let (x, xd, xdd) = generic_state(&model);
        let a = operation_table(&model, &x, &xd, &xdd).unwrap();
        let b = operation_table(&model, &x, &xd, &xdd).unwrap();
        assert_eq!(a, b, "{name}: repeat");
        // Another state of the workspace, with every component different.
        let x2 = x + Vector6::new(-0.0031, 0.0012, -0.0024, -0.17, 0.13, -0.05);
        let xd2 = xd.map(|v| -1.7 * v);
        let xdd2 = xdd.map(|v| 0.6 * v);
        let c = operation_table(&model, &x2, &xd2, &xdd2).unwrap();
        for (r, s) in a.coriolis.iter().chain(&a.further).zip(c.coriolis.iter().chain(&c.further)) {
            assert_eq!(r.momentum, s.momentum, "{name}: {}", r.label);
            assert_eq!(r.lagrange, s.lagrange, "{name}: {}", r.label);
        }
    }
}

#[test]
fn generalized_momentum_needs_fewer_operations_than_lagrange() {
    let model = rcid();
    let (x, xd, xdd) = generic_state(&model);
    let t = operation_table(&model, &x, &xd, &xdd).unwrap();
    for row in &t.coriolis {
        let lagrange = row.lagrange.expect("every Table 2 row has a Lagrange count").nontrivial;
        let momentum = row.momentum.nontrivial;
        assert!(
            arithmetic(&momentum) < arithmetic(&lagrange),
            "{}: momentum {momentum:?} vs Lagrange {lagrange:?}",
            row.label
        );
    }
    let total = t.coriolis.iter().find(|r| r.label == "total").unwrap();
    let ratio = arithmetic(&total.lagrange.unwrap().nontrivial) as f64
        / arithmetic(&total.momentum.nontrivial) as f64;
    assert!(ratio >= MIN_TOTAL_RATIO, "ratio {ratio:.2}");
    // The paper's own counts, quoted: its total is the sum of its rows (1 + 1 + 6 + 6 bodies).
    let paper = |f: fn(&pardyn::effort::Row) -> Option<pardyn::effort::PaperCounts>| {
        let rows: Vec<_> = t.coriolis.iter().filter_map(|r| f(r).map(|p| (r.label, p))).collect();
        let get = |l: &str| rows.iter().find(|(label, _)| *label == l).unwrap().1;
        let sum = |g: fn(&pardyn::effort::PaperCounts) -> u64| {
            g(&get("mobile platform"))
                + g(&get("six actuators"))
                + 6 * g(&get("one translating link"))
                + 6 * g(&get("one rotating link"))
        };
        (sum(|p| p.add), sum(|p| p.mul), sum(|p| p.div), get("total"))
    };
    for (add, mul, div, total) in [paper(|r| r.paper_lagrange), paper(|r| r.paper_momentum)] {
        assert_eq!((add, mul, div), (total.add, total.mul, total.div));
    }
}

#[test]
fn the_fast_path_costs_less_than_the_matrix_form() {
    let model = rcid();
    let (x, xd, xdd) = generic_state(&model);
    let t = operation_table(&model, &x, &xd, &xdd).unwrap();
    let get = |l: &str| t.further.iter().find(|r| r.label.starts_with(l)).unwrap().momentum.nontrivial;
    let matrix = get("inverse dynamics, whole call");
    let fast = get("inverse dynamics, fast path");
    assert!(arithmetic(&fast) * 5 < arithmetic(&matrix), "{fast:?} vs {matrix:?}");
    assert!(
        arithmetic(&get("forward dynamics, fast path")) * 2
            < arithmetic(&get("forward dynamics, matrix form"))
    );
}
