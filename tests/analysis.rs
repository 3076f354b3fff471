//! Analysis against independent references: the workspace volume of a mechanism whose workspace
//! has a closed form, the capabilities against a linear program and finite differences of the
//! inverse kinematics, the resolution against forward kinematics, the conditioning index against
//! a Jacobian built by finite differences.

use microlp::{ComparisonOp, OptimizationDirection, Problem};
use nalgebra::{Matrix6, Vector3, Vector6};
use pardyn::analysis::workspace::{self, Grid, tilted_pose};
use pardyn::analysis::{self, ActuatorLimits, Assessment, Criteria, Limit, assess};
use pardyn::kinematics::{ForwardKinematicsOptions, forward_kinematics_from, inverse_kinematics};
use pardyn::{Model, PoseKinematics};
use rand::{RngExt, SeedableRng, rngs::StdRng};

/// The linear program and the closed form solve the same problem in f64; the simplex's own
/// tolerances are about 1e-9 of the largest coefficient.
const LP_AGREEMENT: f64 = 1e-7;

/// Central differences of the inverse kinematics with a step of 1e-6 of the model's size carry
/// a truncation error of order (1e-6)² and a rounding error of order 1e-16 / 1e-6.
const FD_AGREEMENT: f64 = 1e-6;

/// Forward kinematics of a displacement of r = 1e-7 of the stroke differs from the linear map
/// J_C⁻¹ δq by O(r): the relative second-order term, well under 1e-4.
const LINEARIZATION: f64 = 1e-4;

fn presets() -> Vec<(&'static str, Model)> {
    ["rcid", "hexaglide", "gough-stewart", "servo-hexapod"]
        .into_iter()
        .map(|n| (n, Model::preset(n).expect("presets are valid")))
        .collect()
}

/// A pose in the model's task workspace, drawn from `rng`.
fn random_pose(model: &Model, rng: &mut StdRng) -> Vector6<f64> {
    let [r, a] = pardyn::task_space::task_workspace(model);
    let home = model.home_pose();
    let d =
        Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
    let axis =
        Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
    let p = Vector3::new(home[0], home[1], home[2]) + d * (0.5 * r);
    tilted_pose(&p, &Vector3::new(home[3], home[4], home[5]), &axis, 0.5 * a * rng.random_range(0.0..1.0))
}

fn random_unit(rng: &mut StdRng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        if v.norm() > 0.1 && v.norm() <= 1.0 {
            return v.normalize();
        }
    }
}

/// The volume of the intersection of two balls of radii r1, r2 whose centres are d apart.
fn lens(r1: f64, r2: f64, d: f64) -> f64 {
    use std::f64::consts::PI;
    if d >= r1 + r2 {
        0.0
    } else if d <= (r1 - r2).abs() {
        4.0 / 3.0 * PI * r1.min(r2).powi(3)
    } else {
        PI * (r1 + r2 - d).powi(2) * (d * d + 2.0 * d * (r1 + r2) - 3.0 * (r1 - r2).powi(2)) / (12.0 * d)
    }
}

/// A Gough–Stewart whose legs 3..6 have strokes too long to limit ([0.01, 5] m, against joint
/// distances of 1.6–3.8 m): at the home orientation its workspace is the intersection of the two
/// spherical shells of legs 1 and 2 about c_i = b_i − p_i, radii in their strokes, whose volume is
/// four lens volumes by inclusion–exclusion, less at most the four balls of 1 cm about c_3..c_6
/// where those legs would be too short. The legs are the paper's, without spin: their universal
/// joints, which lock where a leg lies along a joint's first axis, are not part of the closed form.
/// The platform joints are raised 3 m above P (P 3 m lower, the legs unchanged), so that every
/// shell lies below the base plane, on home's side of it: the mirror poses through the base, which
/// the kinematics refuses, are not part of the closed form either.
#[test]
fn constant_orientation_volume_converges_to_the_closed_form() {
    const SHORT: f64 = 0.01;
    const RAISE: f64 = 3.0;
    let base = Model::preset("gough-stewart").unwrap();
    let mut spec = base.spec().clone();
    let mechanism = spec.mechanism.as_mut().unwrap();
    mechanism.leg_spin = Some(pardyn::model::LegSpin::Neglected);
    mechanism.home.as_mut().unwrap()[2] -= RAISE;
    let legs = spec.legs.as_mut().unwrap();
    for leg in legs.iter_mut() {
        leg.platform.as_mut().unwrap()[2] += RAISE;
    }
    for leg in legs.iter_mut().skip(2) {
        leg.stroke = Some([SHORT, 5.0]);
    }
    let model = Model::from_spec(&spec).unwrap();
    let c = |i: usize| model.base_point(i) - model.platform_point(i);
    let [lo1, hi1] = model.stroke(0);
    let [lo2, hi2] = model.stroke(1);
    let d = (c(0) - c(1)).norm();
    for j in 2..6 {
        assert!((c(j) - c(0)).norm() + hi1 < 5.0, "leg {} would limit at its long end", j + 1);
    }
    let short_ends = 4.0 * 4.0 / 3.0 * std::f64::consts::PI * SHORT.powi(3);
    let exact = lens(hi1, hi2, d) - lens(lo1, hi2, d) - lens(hi1, lo2, d) + lens(lo1, lo2, d);
    let criteria = Criteria { max_condition: f64::INFINITY, strokes: true };
    let home = model.home_pose();
    let orientation = [Vector3::new(home[3], home[4], home[5])];
    let mut grid = Grid::covering(&(c(0) - Vector3::repeat(hi1)), &(c(0) + Vector3::repeat(hi1)), 0.1);
    let mut bounds = Vec::new();
    for _ in 0..2 {
        let map = workspace::map(&model, &grid, &orientation, &criteria).unwrap();
        let (volume, bound) = (map.volume(), map.boundary_volume());
        assert!(
            (volume - exact).abs() <= bound + short_ends,
            "step {}: volume {volume} m³ against the closed form {exact} m³, beyond the bound {bound}",
            grid.step
        );
        for (limit, _) in map.limit_counts() {
            assert!(
                matches!(limit, Limit::Stroke(_) | Limit::LegSingularity(_) | Limit::PlatformSingularity),
                "step {}: a cell limited by {limit}",
                grid.step
            );
        }
        assert!(map.limit_counts().iter().any(|(l, _)| *l == Limit::Stroke(1)));
        assert!(map.limit_counts().iter().any(|(l, _)| *l == Limit::Stroke(2)));
        bounds.push(bound);
        grid = grid.refined();
    }
    let ratio = bounds[1] / bounds[0];
    assert!((0.4..0.6).contains(&ratio), "halving the step scaled the error bound by {ratio}, not about 1/2");
}

/// A cone of zero half-angle is the constant-orientation workspace, and a wider cone keeps only
/// positions of it.
#[test]
fn the_total_orientation_workspace_lies_inside_the_constant_orientation_one() {
    for (name, model) in presets() {
        let home = model.home_pose();
        let base = Vector3::new(home[3], home[4], home[5]);
        let criteria = Criteria::default();
        let step = model.mechanism().characteristic_length / 6.0;
        let grid = workspace::auto_grid(&model, &[base], &criteria, step, workspace::MAX_GRID_CELLS).unwrap();
        let constant = workspace::map(&model, &grid, &[base], &criteria).unwrap();
        assert!(!constant.clipped(), "{name}: the automatic grid clips the workspace");
        let zero =
            workspace::map(&model, &grid, &workspace::cone_orientations(&base, 0.0), &criteria).unwrap();
        assert_eq!(zero, constant, "{name}");
        let cone =
            workspace::map(&model, &grid, &workspace::cone_orientations(&base, 0.15), &criteria).unwrap();
        assert!(cone.volume() > 0.0 && cone.volume() < constant.volume(), "{name}");
        for n in 0..grid.len() {
            assert!(!cone.usable(n) || constant.usable(n), "{name}: cell {n}");
        }
    }
}

/// κ of J_C D against the Jacobian built column by column from central differences of the
/// inverse kinematics (translations by h, rotations by h about each axis of {B}).
#[test]
fn the_conditioning_index_matches_a_finite_difference_jacobian() {
    let mut rng = StdRng::seed_from_u64(14);
    for (name, model) in presets() {
        let ell = model.mechanism().characteristic_length;
        for _ in 0..10 {
            let x = random_pose(&model, &mut rng);
            let pk = PoseKinematics::new(&model, &x).unwrap();
            let c = analysis::conditioning(&model, &pk);
            let h = 1e-6 * ell;
            let p = Vector3::new(x[0], x[1], x[2]);
            let o = Vector3::new(x[3], x[4], x[5]);
            let ik = |x: Vector6<f64>| inverse_kinematics(&model, &x).unwrap();
            let mut j = Matrix6::zeros();
            for k in 0..3 {
                let e = Vector3::ith(k, 1.0);
                let dp = (ik(tilted_pose(&(p + e * h), &o, &e, 0.0))
                    - ik(tilted_pose(&(p - e * h), &o, &e, 0.0)))
                    / (2.0 * h);
                j.set_column(k, &dp);
                // Rotation by h/ℓ rad: the column of ω scaled by ℓ.
                let a = h / ell;
                let dr = (ik(tilted_pose(&p, &o, &e, a)) - ik(tilted_pose(&p, &o, &e, -a))) / (2.0 * a) / ell;
                j.set_column(3 + k, &dr);
            }
            let s = j.singular_values();
            let kappa = s.max() / s.min();
            assert!(
                (c.condition - kappa).abs() <= FD_AGREEMENT * kappa,
                "{name}: kappa {} against {kappa} from differences",
                c.condition
            );
            // Rows of unit lines: the same matrix with each row over |w_i| = its translation part.
            let mut lines = j;
            for r in 0..6 {
                let n = lines.fixed_view::<1, 3>(r, 0).norm();
                for col in 0..6 {
                    lines[(r, col)] /= n;
                }
            }
            let s = lines.singular_values();
            let kappa_lines = s.max() / s.min();
            assert!(
                (c.line_condition - kappa_lines).abs() <= FD_AGREEMENT * kappa_lines,
                "{name}: line conditioning {} against {kappa_lines}",
                c.line_condition
            );
        }
    }
}

/// The RCID's platform singularity at the home position near θ = −61.8° (the kinematics'
/// documented example) is found as a Type-II limit with the legs' own measures far from zero, and
/// a tilt that turns one link horizontal is a Type-I limit naming a leg.
#[test]
fn type_one_and_type_two_singularities_are_told_apart() {
    let model = Model::rcid();
    let home = model.home_pose();
    let criteria = Criteria { max_condition: 1e4, strokes: false };
    let mut theta = 0.0;
    let mut limit = None;
    while theta > -1.2 {
        theta -= 1e-3;
        let x = Vector6::new(home[0], home[1], home[2], 0.0, theta, 0.0);
        match assess(&model, &x, &criteria).unwrap() {
            Assessment::Usable { .. } => {}
            Assessment::Limited(l) => {
                limit = Some(l);
                break;
            }
        }
    }
    assert_eq!(limit, Some(Limit::PlatformSingularity), "at theta = {theta}");
    assert!((theta + 1.0786).abs() < 0.02, "the singularity at theta = {theta} rad, not near -61.8 deg");
    let before = PoseKinematics::new_ignoring_stroke(
        &model,
        &Vector6::new(home[0], home[1], home[2], 0.0, theta + 0.01, 0.0),
    )
    .unwrap();
    let c = analysis::conditioning(&model, &before);
    assert!(c.weakest_leg().1 > 0.1, "the legs are far from their own singularity: {:?}", c.leg_measure);
    assert!(c.line_condition > 100.0, "the lines are nearly dependent: {}", c.line_condition);
    // Moving P sideways stretches the links towards the horizontal until one cannot follow.
    let mut y = 0.0;
    let limit = loop {
        y += 1e-4;
        let x = Vector6::new(home[0], home[1] + y, home[2], 0.0, 0.0, 0.0);
        if let Some(l) =
            assess(&model, &x, &Criteria { max_condition: f64::INFINITY, strokes: false }).unwrap().limit()
        {
            break l;
        }
    };
    assert!(matches!(limit, Limit::LegSingularity(_) | Limit::Reach(_)), "{limit}");
    let last = PoseKinematics::new_ignoring_stroke(
        &model,
        &Vector6::new(home[0], home[1] + y - 2e-4, home[2], 0.0, 0.0, 0.0),
    )
    .unwrap();
    let (leg, mu) = analysis::conditioning(&model, &last).weakest_leg();
    assert_eq!(Some(leg), limit.leg(), "the leg nearest its singularity is the one that fails");
    assert!(mu < 0.05, "leg {leg} at mu = {mu}");
}

/// max α with J_Cᵀ τ = α w and |τ_i| ≤ τ_max,i, by the simplex method.
fn lp_wrench(pk: &PoseKinematics<f64>, limit: &[f64; 6], w: &Vector6<f64>) -> f64 {
    lp_wrench_under(pk, limit, &Vector6::zeros(), w)
}

/// max α with J_Cᵀ (τ − τ₀) = α w and |τ_i| ≤ τ_max,i (the actuators already spending τ₀), by
/// the simplex method.
fn lp_wrench_under(pk: &PoseKinematics<f64>, limit: &[f64; 6], load: &Vector6<f64>, w: &Vector6<f64>) -> f64 {
    let mut p = Problem::new(OptimizationDirection::Maximize);
    let alpha = p.add_var(1.0, (0.0, f64::INFINITY));
    let tau: Vec<_> = (0..6).map(|i| p.add_var(0.0, (-limit[i], limit[i]))).collect();
    for r in 0..6 {
        let mut expr: Vec<_> = (0..6).map(|i| (tau[i], pk.j_c[(i, r)])).collect();
        expr.push((alpha, -w[r]));
        let held: f64 = (0..6).map(|i| pk.j_c[(i, r)] * load[i]).sum();
        p.add_constraint(expr.as_slice(), ComparisonOp::Eq, held);
    }
    match p.solve().expect("the program is feasible and bounded") {
        microlp::SolveOutcome::Solution(s) => s.objective(),
        other => panic!("the simplex did not finish: {other:?}"),
    }
}

#[test]
fn force_and_moment_capabilities_match_a_linear_program() {
    let mut rng = StdRng::seed_from_u64(2008);
    for (name, model) in presets() {
        let limits = [900.0, 1000.0, 1100.0, 950.0, 1050.0, 1000.0];
        for _ in 0..4 {
            let x = random_pose(&model, &mut rng);
            let pk = PoseKinematics::new(&model, &x).unwrap();
            let cap = analysis::capability(
                &model,
                &pk,
                &ActuatorLimits { force: Some(limits), ..Default::default() },
            );
            for (extreme, offset) in [(cap.force.unwrap(), 0), (cap.moment.unwrap(), 3)] {
                let embed = |u: &Vector3<f64>| {
                    let mut w = Vector6::zeros();
                    w.fixed_rows_mut::<3>(offset).copy_from(u);
                    w
                };
                let worst_lp = lp_wrench(&pk, &limits, &embed(&extreme.direction));
                assert!(
                    (worst_lp - extreme.value).abs() <= LP_AGREEMENT * extreme.value,
                    "{name}: worst {} against the program's {worst_lp}",
                    extreme.value
                );
                for _ in 0..40 {
                    let u = random_unit(&mut rng);
                    let lp = lp_wrench(&pk, &limits, &embed(&u));
                    let (closed, _) = analysis::capability::wrench_along(&pk, &limits, &embed(&u));
                    assert!((lp - closed).abs() <= LP_AGREEMENT * lp, "{name}: {closed} against {lp}");
                    assert!(
                        lp >= extreme.value * (1.0 - LP_AGREEMENT),
                        "{name}: a direction worse than the worst"
                    );
                }
            }
        }
    }
}

/// With the robot's own weight held, the force and moment left, their signed worst directions and
/// the payload are a linear program's over the shifted actuator box; the ratings are set just
/// above the weight's largest actuator force, so the shift matters.
#[test]
fn capabilities_holding_the_weight_match_a_linear_program() {
    let mut rng = StdRng::seed_from_u64(2026);
    for (name, model) in presets() {
        for _ in 0..3 {
            let x = random_pose(&model, &mut rng);
            let pk = PoseKinematics::new(&model, &x).unwrap();
            let load = pardyn::dynamics::gravity_forces(&model, &pk);
            let top = load.amax();
            assert!(top > 0.0, "{name}: the weight loads the actuators");
            let limits: [f64; 6] = std::array::from_fn(|i| top * (1.5 + 0.1 * i as f64));
            let ratings = ActuatorLimits { force: Some(limits), hold_weight: true, ..Default::default() };
            let cap = analysis::capability(&model, &pk, &ratings);
            let free = analysis::capability(
                &model,
                &pk,
                &ActuatorLimits { force: Some(limits), ..Default::default() },
            );
            for (extreme, unloaded, offset) in
                [(cap.force.unwrap(), free.force.unwrap(), 0), (cap.moment.unwrap(), free.moment.unwrap(), 3)]
            {
                assert!(extreme.value < unloaded.value, "{name}: holding the weight costs capability");
                let embed = |u: &Vector3<f64>| {
                    let mut w = Vector6::zeros();
                    w.fixed_rows_mut::<3>(offset).copy_from(u);
                    w
                };
                let worst_lp = lp_wrench_under(&pk, &limits, &load, &embed(&extreme.direction));
                assert!(
                    (worst_lp - extreme.value).abs() <= LP_AGREEMENT * extreme.value,
                    "{name}: worst {} against the program's {worst_lp}",
                    extreme.value
                );
                let opposite = lp_wrench_under(&pk, &limits, &load, &embed(&-extreme.direction));
                assert!(opposite > extreme.value, "{name}: the opposite of the worst direction is better");
                for _ in 0..30 {
                    let u = random_unit(&mut rng);
                    let lp = lp_wrench_under(&pk, &limits, &load, &embed(&u));
                    let (closed, _) =
                        analysis::capability::wrench_along_under(&pk, &limits, &load, &embed(&u));
                    assert!((lp - closed).abs() <= LP_AGREEMENT * lp, "{name}: {closed} against {lp}");
                    assert!(
                        lp >= extreme.value * (1.0 - LP_AGREEMENT),
                        "{name}: a direction worse than the worst"
                    );
                }
            }
            let g = model.gravity();
            let (mass, leg) = cap.payload.unwrap();
            let lp = lp_wrench_under(&pk, &limits, &load, &embed3(&(-g / g.norm())));
            assert!(
                (mass * g.norm() - lp).abs() <= LP_AGREEMENT * lp,
                "{name}: payload {mass} kg against {lp} N"
            );
            assert!((1..=6).contains(&leg));
        }
    }
}

/// [F; 0].
fn embed3(f: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0)
}

#[test]
fn speed_capabilities_match_differences_of_the_inverse_kinematics() {
    let mut rng = StdRng::seed_from_u64(61);
    for (name, model) in presets() {
        let ell = model.mechanism().characteristic_length;
        let limits = [0.3, 0.25, 0.3, 0.35, 0.3, 0.28];
        for _ in 0..4 {
            let x = random_pose(&model, &mut rng);
            let pk = PoseKinematics::new(&model, &x).unwrap();
            let cap = analysis::capability(
                &model,
                &pk,
                &ActuatorLimits { speed: Some(limits), ..Default::default() },
            );
            let p = Vector3::new(x[0], x[1], x[2]);
            let o = Vector3::new(x[3], x[4], x[5]);
            let ik = |x: Vector6<f64>| inverse_kinematics(&model, &x).unwrap();
            let h = 1e-6 * ell;
            // The largest α with |q̇_i| ≤ limit_i along a unit translation u or rotation about u.
            let translation = |u: &Vector3<f64>| {
                let qd = (ik(tilted_pose(&(p + u * h), &o, u, 0.0))
                    - ik(tilted_pose(&(p - u * h), &o, u, 0.0)))
                    / (2.0 * h);
                (0..6).map(|i| limits[i] / qd[i].abs()).fold(f64::INFINITY, f64::min)
            };
            let rotation = |u: &Vector3<f64>| {
                let a = h / ell;
                let qd = (ik(tilted_pose(&p, &o, u, a)) - ik(tilted_pose(&p, &o, u, -a))) / (2.0 * a);
                (0..6).map(|i| limits[i] / qd[i].abs()).fold(f64::INFINITY, f64::min)
            };
            for (extreme, along) in [
                (cap.speed.unwrap(), &translation as &dyn Fn(&Vector3<f64>) -> f64),
                (cap.angular_speed.unwrap(), &rotation),
            ] {
                let at_worst = along(&extreme.direction);
                assert!(
                    (at_worst - extreme.value).abs() <= FD_AGREEMENT * extreme.value,
                    "{name}: worst {} against {at_worst} from differences",
                    extreme.value
                );
                for _ in 0..40 {
                    assert!(along(&random_unit(&mut rng)) >= extreme.value * (1.0 - FD_AGREEMENT), "{name}");
                }
            }
        }
    }
}

/// The worst position and orientation error over the box of actuator errors, against forward
/// kinematics of every vertex of the box.
#[test]
fn resolution_errors_match_forward_kinematics_of_the_box_vertices() {
    let mut rng = StdRng::seed_from_u64(7);
    for (name, model) in presets() {
        let span = model.stroke(0)[1] - model.stroke(0)[0];
        let r: [f64; 6] = std::array::from_fn(|i| 1e-7 * span * (1.0 + 0.1 * i as f64));
        // Forward kinematics converged to 1e-6 of the displacement.
        let options = ForwardKinematicsOptions { tolerance: 1e-6 * r[0], ..Default::default() };
        let x = random_pose(&model, &mut rng);
        let pk = PoseKinematics::new(&model, &x).unwrap();
        let cap =
            analysis::capability(&model, &pk, &ActuatorLimits { resolution: Some(r), ..Default::default() });
        let (mut position, mut orientation) = (0.0f64, 0.0f64);
        let r0 = pardyn::kinematics::rotation(x[3], x[4], x[5]);
        for signs in 0..64u32 {
            let dq = Vector6::from_fn(|k, _| if signs & (1 << k) != 0 { r[k] } else { -r[k] });
            let y = forward_kinematics_from(&model, &(pk.l + dq), &x, &options).unwrap();
            position = position.max((y.fixed_rows::<3>(0) - x.fixed_rows::<3>(0)).norm());
            let dr = pardyn::kinematics::rotation(y[3], y[4], y[5]) * r0.transpose();
            // sin of the angle from the skew part: acos of the trace loses digits at small angles.
            let v = Vector3::new(dr[(2, 1)] - dr[(1, 2)], dr[(0, 2)] - dr[(2, 0)], dr[(1, 0)] - dr[(0, 1)]);
            orientation = orientation.max((0.5 * v.norm()).asin());
        }
        let (p, o) = (cap.position_error.unwrap(), cap.orientation_error.unwrap());
        assert!((p - position).abs() <= LINEARIZATION * position, "{name}: {p} m against {position} m");
        assert!(
            (o - orientation).abs() <= LINEARIZATION * orientation,
            "{name}: {o} rad against {orientation} rad"
        );
    }
}

/// Every tilt below the reported one is usable and the reported limit is met just beyond it.
#[test]
fn tilt_limits_are_the_first_failing_tilt() {
    for (name, model) in presets() {
        let home = model.home_pose();
        let p = Vector3::new(home[0], home[1], home[2]);
        let o = Vector3::new(home[3], home[4], home[5]);
        let criteria = Criteria::default();
        let tilts = workspace::tilt_limits(&model, &p, &o, 12, &criteria).unwrap();
        assert_eq!(tilts.len(), 12);
        for t in &tilts {
            let axis = workspace::tilt_axis(t.azimuth);
            assert!(t.tilt > 0.0, "{name}: no tilt at all towards {}", t.azimuth);
            for k in 0..=50 {
                let a = t.tilt * k as f64 / 50.0;
                assert!(
                    assess(&model, &tilted_pose(&p, &o, &axis, a), &criteria).unwrap().limit().is_none(),
                    "{name}"
                );
            }
            if t.limit.is_none() {
                assert_eq!(t.tilt, workspace::MAX_TILT, "{name}");
                continue;
            }
            // Just beyond, the pose fails; where the reported limit is a stroke, that leg is out.
            let beyond = tilted_pose(&p, &o, &axis, t.tilt + 1e-6);
            assert!(assess(&model, &beyond, &criteria).unwrap().limit().is_some(), "{name}: {}", t.azimuth);
            if let Some(Limit::Stroke(leg)) = t.limit {
                let q = PoseKinematics::new_ignoring_stroke(&model, &beyond).unwrap().l[leg - 1];
                let [lo, hi] = model.stroke(leg - 1);
                assert!(q < lo || q > hi, "{name}: leg {leg} at q = {q} inside [{lo}, {hi}]");
            }
        }
    }
}

/// The design parameters change the model file as documented, checked on the file's numbers.
#[test]
fn design_parameters_change_the_geometry_as_documented() {
    use pardyn::analysis::sweep::{Parameter, apply};
    let gs = Model::preset("gough-stewart").unwrap();
    let spec = gs.spec();
    let neutral: Vec<(Parameter, f64)> = [
        Parameter::BaseRadius,
        Parameter::PlatformRadius,
        Parameter::BaseHalfAngle,
        Parameter::PlatformHalfAngle,
    ]
    .map(|p| (p, p.neutral()))
    .to_vec();
    assert_eq!(&apply(spec, &neutral).unwrap(), spec, "neutral values leave the design as built");
    let wider = apply(spec, &[(Parameter::BaseRadius, 1.25), (Parameter::PlatformHalfAngle, 0.05)]).unwrap();
    let (before, after) = (spec.legs.as_ref().unwrap(), wider.legs.as_ref().unwrap());
    for i in 0..6 {
        let (b0, b1) = (before[i].base.unwrap(), after[i].base.unwrap());
        assert!((b1[0].hypot(b1[1]) - 1.25 * b0[0].hypot(b0[1])).abs() < 1e-12, "leg {}", i + 1);
        assert_eq!(b1[2], b0[2]);
        let (p0, p1) = (before[i].platform.unwrap(), after[i].platform.unwrap());
        let turned = p1[1].atan2(p1[0]) - p0[1].atan2(p0[0]);
        let expected = if i % 2 == 0 { -0.05 } else { 0.05 };
        let d = (turned - expected + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        assert!(d.abs() < 1e-12, "leg {}: turned by {turned}", i + 1);
        assert!((p1[0].hypot(p1[1]) - p0[0].hypot(p0[1])).abs() < 1e-12);
    }
    let hg = Model::preset("hexaglide").unwrap();
    let tilted =
        apply(hg.spec(), &[(Parameter::RailInclination, 0.1), (Parameter::LinkLength, 1.1)]).unwrap();
    for (a, b) in hg.spec().legs.as_ref().unwrap().iter().zip(tilted.legs.as_ref().unwrap()) {
        let (r0, r1) = (Vector3::from(a.rail.unwrap()), Vector3::from(b.rail.unwrap()));
        assert!((r0.angle(&r1) - 0.1).abs() < 1e-12, "the rail turns by the inclination");
        assert!((b.link_length.unwrap() - 1.1 * a.link_length.unwrap()).abs() < 1e-12);
    }
    assert!(apply(gs.spec(), &[(Parameter::LinkLength, 1.1)]).is_err(), "a 6-UPS has no link");
    assert!(apply(Model::rcid().spec(), &[(Parameter::RailInclination, 0.1)]).is_err());
    let rcid = apply(Model::rcid().spec(), &[(Parameter::LinkLength, 1.2)]).unwrap();
    assert!(
        (rcid.geometry.unwrap().link_length.unwrap()
            - 1.2 * Model::rcid().spec().geometry.as_ref().unwrap().link_length.unwrap())
        .abs()
            < 1e-15
    );
    // The RCID's `[geometry]` keys, each varied, read from the joints of the model they make: the
    // base joints 1.1 times as far from the axis, the platform joints 1.2 times, each turned about
    // the axis by the change of its half angle (0.03 at the base, 0.02 at the platform) in the
    // sense docs/model/rcid-model.md gives it: β = [φ_B, 120°−φ_B, 120°+φ_B, 240°−φ_B, 240°+φ_B,
    // −φ_B], π = [60°−φ_P, 60°+φ_P, 180°−φ_P, 180°+φ_P, 300°−φ_P, 300°+φ_P].
    let built = Model::rcid();
    let varied = Model::from_spec(
        &apply(
            built.spec(),
            &[
                (Parameter::BaseRadius, 1.1),
                (Parameter::PlatformRadius, 1.2),
                (Parameter::BaseHalfAngle, 0.03),
                (Parameter::PlatformHalfAngle, 0.02),
            ],
        )
        .unwrap(),
    )
    .unwrap();
    let (m0, m1) = (built.mechanism(), varied.mechanism());
    let angle = |p: Vector3<f64>| p[1].atan2(p[0]);
    let wrapped =
        |a: f64| (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    for i in 0..6 {
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        for (name, p0, p1, scale, turn) in [
            ("base", m0.base_point(i), m1.base_point(i), 1.1, 0.03 * sign),
            ("platform", m0.platform_point(i), m1.platform_point(i), 1.2, -0.02 * sign),
        ] {
            let (r0, r1) = (p0[0].hypot(p0[1]), p1[0].hypot(p1[1]));
            assert!(
                (r1 - scale * r0).abs() < 1e-12,
                "RCID leg {}: the {name} joint at radius {r1}, {r0} built",
                i + 1
            );
            let turned = wrapped(angle(p1) - angle(p0));
            assert!((turned - turn).abs() < 1e-12, "RCID leg {}: the {name} joint turned by {turned}", i + 1);
            assert_eq!(p1[2], p0[2]);
        }
    }
}

/// `task_space::find` bisects each limit to 2⁻²⁴ of a bracket at most as wide as the value it
/// finds (the bracket doubles from below): the value is within 6e-8 relative below the probes'
/// true limit, so the probes pass 1e-6 inside it and fail 1e-6 beyond it.
const BISECTED: f64 = 1e-6;

/// The radius and the angle are each `MARGIN` times the same factor times their limit alone: the
/// factors recovered from the two differ by a few roundings.
const ONE_FACTOR: f64 = 1e-12;

/// The task workspace that `task_space::find` searches for the Gough–Stewart, against the probes
/// of its documentation evaluated in the test without the library's kinematics: leg lengths
/// |o + R p_i − b_i| inside the file's strokes and the conditioning index (the SVD of J_C D built
/// from the legs' unit vectors) within `CONDITION_GROWTH` times home's, with R formed by the
/// axis–angle rotation from home. The radius alone passes its 26 directions just inside what
/// `find` reports and fails just beyond; the same for the angle alone about the 26 axes; the
/// common factor on both passes the 14 × 14 combined probes at full and half size (and is 1 or
/// fails just beyond); the reported workspace is `MARGIN` of the scaled limits.
#[test]
fn the_task_workspace_found_is_the_largest_its_probes_allow() {
    use nalgebra::{Rotation3, Unit};
    let model = Model::preset("gough-stewart").unwrap();
    let gs = super::common::GoughStewart::new();
    let home = model.home_pose();
    let (o0, r0) = (Vector3::new(home[0], home[1], home[2]), super::common::ClosedForm::rotation(&home));
    let limit = pardyn::task_space::CONDITION_GROWTH * gs.condition_at(&o0, &r0);
    let ok = |d: &Vector3<f64>, axis: &Vector3<f64>, angle: f64| {
        let r = Rotation3::from_axis_angle(&Unit::new_normalize(*axis), angle) * r0;
        let o = o0 + d;
        gs.inside_strokes_at(&o, &r) && gs.condition_at(&o, &r) <= limit
    };
    let mut directions = vec![];
    for i in -1..=1 {
        for j in -1..=1 {
            for k in -1..=1 {
                if (i, j, k) != (0, 0, 0) {
                    directions.push(Vector3::new(i as f64, j as f64, k as f64).normalize());
                }
            }
        }
    }
    // Face centres and corners.
    let extreme: Vec<Vector3<f64>> =
        directions.iter().filter(|d| d.iter().filter(|c| c.abs() > 1e-12).count() != 2).copied().collect();
    assert_eq!(extreme.len(), 14);
    let z = Vector3::z();
    let radial = |r: f64| directions.iter().all(|d| ok(&(d * r), &z, 0.0));
    let turned = |a: f64| directions.iter().all(|axis| ok(&Vector3::zeros(), axis, a));
    let both = |r: f64, a: f64| {
        radial(r)
            && turned(a)
            && [1.0, 0.5]
                .iter()
                .all(|s| extreme.iter().all(|d| extreme.iter().all(|axis| ok(&(d * (r * s)), axis, a * s))))
    };
    let found = pardyn::task_space::find(&model);
    let (r, a) = (found.radius_alone, found.angle_alone);
    assert!(radial(r * (1.0 - BISECTED)), "the radius alone {r} m fails its probes");
    assert!(!radial(r * (1.0 + BISECTED)), "the radius alone {r} m is not the limit");
    assert!(turned(a * (1.0 - BISECTED)), "the angle alone {a} rad fails its probes");
    assert!(!turned(a * (1.0 + BISECTED)), "the angle alone {a} rad is not the limit");
    let margin = pardyn::task_space::MARGIN;
    let factor = found.radius / (margin * r);
    assert!((found.angle / (margin * a) - factor).abs() <= ONE_FACTOR, "{found:?}: one factor on both");
    assert!(factor > 0.0 && factor <= 1.0, "{found:?}");
    assert!(both(factor * r * (1.0 - BISECTED), factor * a * (1.0 - BISECTED)), "{found:?}");
    assert!(
        factor == 1.0 || !both(factor * r * (1.0 + BISECTED), factor * a * (1.0 + BISECTED)),
        "{found:?}: the common factor is not the limit"
    );
    // The combined probes bind on this robot (the factor is about 0.51), so the common factor's
    // bisection is what the last two assertions test, not the shortcut of a factor of 1.
    assert!(factor < 0.9, "{found:?}: the combined probes do not bind");
}
