//! The operation counts themselves, through the public surface: the counting scalar on small
//! expressions whose counts are known by hand, and the fast path's counts on the RCID, which
//! BENCHMARKS.md quotes and `pardyn ops` prints, pinned so that a change to them is deliberate.

use assert_cmd::Command;
use nalgebra::{Matrix3, Vector3};
use pardyn::effort::generic_state;
use pardyn::scalar::{Counted, OpCounts, count};
use pardyn::{Model, Real};

fn vars(v: [f64; 3]) -> Vector3<Counted> {
    Vector3::from(v.map(Counted::var))
}

/// Only the arithmetic fields, in a form that names them in a failure.
fn arithmetic(c: &OpCounts) -> [(&'static str, u64); 6] {
    [("add", c.add), ("mul", c.mul), ("div", c.div), ("neg", c.neg), ("sqrt", c.sqrt), ("sin", c.sin)]
}

#[test]
fn small_expressions_count_what_a_hand_count_gives() {
    let (a, b) = (vars([0.3, -1.2, 2.0]), vars([1.1, 0.4, -0.7]));
    // a · b: three products and two sums (nalgebra starts the sum at a fixed zero, which is
    // trivial and not counted as non-trivial).
    let (_, t) = count(|| a.dot(&b));
    assert_eq!(
        arithmetic(&t.nontrivial),
        [("add", 2), ("mul", 3), ("div", 0), ("neg", 0), ("sqrt", 0), ("sin", 0)]
    );
    // a × b: six products and three differences.
    let (_, t) = count(|| a.cross(&b));
    assert_eq!(
        arithmetic(&t.nontrivial),
        [("add", 3), ("mul", 6), ("div", 0), ("neg", 0), ("sqrt", 0), ("sin", 0)]
    );
    // |a|: the dot product and a square root.
    let (_, t) = count(|| a.dot(&a).sqrt());
    assert_eq!(
        arithmetic(&t.nontrivial),
        [("add", 2), ("mul", 3), ("div", 0), ("neg", 0), ("sqrt", 1), ("sin", 0)]
    );
    // A constant matrix times a variable vector: diag(2, 1, 0) folds its unit and its zero,
    // and the zero products' sums away: 1 product, no sum left.
    let d = Matrix3::from_diagonal(&Vector3::new(2.0, 1.0, 0.0)).map(<Counted as Real>::constant);
    let (_, t) = count(|| d * a);
    assert_eq!(t.nontrivial.mul, 1, "only 2·a_x is a real product");
    assert_eq!(t.nontrivial.add, 0, "every sum has a fixed zero operand");
    assert!(t.executed.mul >= 9, "the folded products still run: {}", t.executed.mul);
}

/// The fast path's non-trivial counts on the RCID at the counting state (BENCHMARKS.md:
/// 576 add, 654 mult, 18 div, 12 sqrt/sin/cos; 595 and 687 while the pose kinematics formed J_E and J_A ė was a matrix product): the paper's point is this figure.
const RCID_FAST_PATH: [(&str, u64); 4] = [("add", 576), ("mul", 654), ("div", 18), ("sqrt+sin+cos", 12)];

#[test]
fn the_fast_path_costs_what_the_benchmarks_say() {
    let model = Model::rcid();
    let (x, xd, xdd) = generic_state(&model);
    let c = |v: &nalgebra::Vector6<f64>| v.map(Counted::var);
    let (tau, t) = count(|| pardyn::inverse_dynamics_fast(&model, &c(&x), &c(&xd), &c(&xdd), None));
    let tau = tau.unwrap();
    // The counted call computes the same τ as the f64 one.
    let plain = pardyn::inverse_dynamics_fast(&model, &x, &xd, &xdd, None).unwrap();
    assert!((0..6).all(|i| tau[i].get() == plain[i]), "the counting scalar changes no value");
    let n = t.nontrivial;
    assert_eq!(
        [("add", n.add), ("mul", n.mul), ("div", n.div), ("sqrt+sin+cos", n.sqrt + n.sin + n.cos)],
        RCID_FAST_PATH
    );
    assert_eq!((n.atan2, n.tanh), (0, 0), "no arctangent or friction on the RCID path");
    // And `pardyn ops` prints the same row.
    let out = Command::cargo_bin("pardyn").unwrap().arg("ops").assert().success().get_output().stdout.clone();
    let text = String::from_utf8(out).unwrap();
    let row = text.lines().find(|l| l.contains("inverse dynamics, fast path")).expect("the fast-path row");
    let cells: Vec<&str> = row.split('|').map(str::trim).filter(|c| !c.is_empty()).collect();
    assert_eq!(&cells[cells.len() - 4..], ["576", "654", "18", "12"], "{row}");
}
