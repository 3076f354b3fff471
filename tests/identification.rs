//! The identification regressor on every leg type: τ = Y π + τ_w against the inverse dynamics
//! and against the Lagrange formulation for models with other inertial parameters and friction;
//! π and the model file; the base parameters and the combinations they must contain.

use super::common;

use common::*;
use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};
use pardyn::effort::sample_states;
use pardyn::identification::{base_parameters, model_with_parameters, names, regressor, standard_parameters};
use pardyn::kinematics::PoseKinematics;
use pardyn::model::{FrictionSpec, PerActuator};
use pardyn::{Model, inverse_dynamics_fast, lagrange};

/// Y π against the inverse dynamics: two different sums of the same exact terms, rounded over
/// ~10³ operations on forces up to ~10³ N.
const REGRESSOR_RELATIVE: f64 = 1e-10;
/// Against the Lagrange formulation: second derivatives of the energies by dual numbers, then a
/// J_E solve; ~1e-13 observed.
const LAGRANGE_RELATIVE: f64 = 1e-9;

/// `model` with other inertial parameters (index `k` picks the variation) and friction: masses
/// scaled by 0.6–1.4, centres of mass moved, the platform's inertia rotated and scaled, the
/// leg bodies' moments scaled up by up to 50 %.
fn perturbed(model: &Model, k: usize) -> Model {
    let f = |a: f64| 1.0 + 0.4 * (a * (k as f64 + 1.0)).sin();
    let mut spec = model.spec().clone();
    let ell = model.mechanism().characteristic_length;
    let p = spec.platform.as_mut().unwrap();
    p.mass = p.mass.map(|m| m * f(0.7));
    p.com = Some([0.2 * ell * (f(1.1) - 1.0), -0.15 * ell * (f(1.9) - 1.0), 0.1 * ell * f(0.3)]);
    let i = model.platform().inertia;
    let r = Rotation3::from_euler_angles(0.3 * f(2.3), -0.2 * f(0.9), 0.5 * f(1.7));
    let i: Matrix3<f64> = r.matrix() * i * r.matrix().transpose() * f(1.3);
    p.inertia = Some(vec![i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]]);
    let scale_inertia = |i: Option<[f64; 3]>, s: f64| i.map(|[a, b, c]| [a, b * s, c * s]);
    if let Some(a) = spec.actuator.as_mut() {
        a.mass = a.mass.map(|m| m * f(2.9));
    }
    if let Some(l) = spec.link.as_mut() {
        l.mass = l.mass.map(|m| m * f(3.1));
        l.com_offset = l.com_offset.map(|b| b * (0.5 + 0.4 * f(0.5)));
        l.inertia = scale_inertia(l.inertia, 1.0 + 0.5 * (f(0.8) - 0.6));
    }
    for body in [spec.cylinder.as_mut(), spec.piston.as_mut()].into_iter().flatten() {
        body.mass = body.mass.map(|m| m * f(1.5));
        body.com_offset = body.com_offset.map(|e| e * f(2.1));
        body.inertia = scale_inertia(body.inertia, 1.0 + 0.5 * (f(0.6) - 0.6));
    }
    if let Some(c) = spec.crank.as_mut() {
        c.mass = c.mass.map(|m| m * f(1.2));
        c.inertia = c.inertia.map(|j| j * (1.0 + 0.5 * (f(2.7) - 0.6)));
    }
    let m = model.moving_mass();
    spec.friction = Some(FrictionSpec {
        viscous: Some(PerActuator::Each([2.0, 2.5, 1.5, 3.0, 2.2, 1.8].map(|v| v * m * f(0.4)))),
        coulomb: Some(PerActuator::Each([0.8, 0.8, 0.9, 0.7, 0.8, 0.85].map(|v| v * m))),
        offset: Some(PerActuator::Each([0.1, -0.2, 0.05, 0.0, 0.3, -0.1].map(|v| v * m))),
        velocity_scale: Some(0.01),
    });
    Model::from_spec(&spec).unwrap_or_else(|e| panic!("variation {k} is a valid model: {e}"))
}

fn every_type() -> Vec<(String, Model)> {
    let mut out: Vec<(String, Model)> = family().into_iter().map(|(n, m)| (n.to_string(), m)).collect();
    out.push(("rcid".into(), Model::rcid()));
    for name in ["hexaglide", "gough-stewart", "servo-hexapod"] {
        out.push((name.into(), Model::preset(name).unwrap()));
    }
    out
}

#[test]
fn the_regressor_times_the_parameters_is_the_inverse_dynamics_on_every_type() {
    for (name, nominal) in every_type() {
        for k in 0..3 {
            let model = perturbed(&nominal, k);
            let pi = standard_parameters(&model);
            assert_eq!(pi.len(), names(model.kind()).len(), "{name}");
            let ell = model.mechanism().characteristic_length;
            let w = Vector6::new(20.0, -10.0, 30.0, 2.0 * ell, -ell, 1.5 * ell) * model.moving_mass();
            for (x, xd, xdd) in sample_states(&nominal, 8) {
                for wrench in [None, Some(&w)] {
                    let r = regressor(&model, &x, &xd, &xdd, wrench).unwrap();
                    let tau = inverse_dynamics_fast(&model, &x, &xd, &xdd, wrench).unwrap();
                    let y_pi = &r.y * &pi;
                    let predicted = Vector6::from_fn(|i, _| y_pi[i]) + r.tau_wrench;
                    let d = (predicted - tau).abs().max() / tau.abs().max();
                    assert!(d < REGRESSOR_RELATIVE, "{name}, variation {k}: Y π off by {d:e}");
                }
            }
        }
    }
}

#[test]
fn the_regressor_agrees_with_the_lagrange_formulation() {
    // Without friction (the Lagrange formulation has none): τ = J_E⁻ᵀ (d/dt ∂ℒ/∂ẋ − ∂ℒ/∂x).
    for (name, nominal) in every_type() {
        let mut spec = perturbed(&nominal, 1).spec().clone();
        spec.friction = None;
        let model = Model::from_spec(&spec).unwrap();
        let pi = standard_parameters(&model);
        for (x, xd, xdd) in sample_states(&nominal, 6) {
            let r = regressor(&model, &x, &xd, &xdd, None).unwrap();
            let f_e = lagrange::dynamics(&model, &x, &xd, &xdd).unwrap().force;
            let tau = PoseKinematics::new(&model, &x).unwrap().actuator_forces(&f_e);
            let y_pi = &r.y * &pi;
            let d = (Vector6::from_fn(|i, _| y_pi[i]) - tau).abs().max() / tau.abs().max();
            assert!(d < LAGRANGE_RELATIVE, "{name}: Y π against Lagrange off by {d:e}");
        }
    }
}

#[test]
fn a_model_built_from_its_parameters_has_the_same_dynamics() {
    for (name, nominal) in every_type() {
        let model = perturbed(&nominal, 2);
        let pi = standard_parameters(&model);
        // The nominal model lends what π does not hold: here the friction's velocity scale.
        let mut spec = nominal.spec().clone();
        spec.friction = Some(FrictionSpec { velocity_scale: Some(0.01), ..FrictionSpec::default() });
        let nominal = Model::from_spec(&spec).unwrap();
        let back = model_with_parameters(&nominal, pi.as_slice()).unwrap();
        let pi_back = standard_parameters(&back);
        let d = (&pi_back - &pi).abs().max() / pi.abs().max();
        assert!(d < REGRESSOR_RELATIVE, "{name}: π → model → π off by {d:e}");
        // The model file it writes reads back to the same model.
        let again = Model::from_toml(&back.spec().to_toml()).unwrap();
        assert_eq!(again.spec(), back.spec(), "{name}");
        for (x, xd, xdd) in sample_states(&nominal, 4) {
            let a = inverse_dynamics_fast(&model, &x, &xd, &xdd, None).unwrap();
            let b = inverse_dynamics_fast(&back, &x, &xd, &xdd, None).unwrap();
            let d = (a - b).abs().max() / a.abs().max();
            assert!(d < REGRESSOR_RELATIVE, "{name}: the model from π moves otherwise, by {d:e}");
        }
    }
}

#[test]
fn parameters_no_rigid_body_has_are_refused() {
    let nominal = Model::preset("gough-stewart").unwrap();
    let mut pi = standard_parameters(&nominal);
    pi[0] = -1.0;
    assert!(model_with_parameters(&nominal, pi.as_slice()).is_err(), "a negative platform mass");
}

/// The index of a parameter by name.
fn index(names: &[String], name: &str) -> usize {
    names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no parameter {name}"))
}

#[test]
fn the_base_parameters_reproduce_the_forces_and_hold_the_known_combinations() {
    for (name, nominal) in every_type() {
        let model = perturbed(&nominal, 0);
        let states = sample_states(&nominal, 60);
        let base = base_parameters(&model, &states).unwrap();
        let n = base.names.len();
        assert_eq!(base.len() + base.dependent.len(), n, "{name}");
        // Every platform parameter and every friction term is identifiable.
        for i in (0..10).chain((0..n).filter(|&i| base.names[i].starts_with("friction."))) {
            assert!(base.independent.contains(&i), "{name}: {} should be identifiable", base.names[i]);
        }
        // Stacked: W π = W₁ π_b at states the base set was not found from.
        let pi = standard_parameters(&model);
        let pi_b = base.of(&pi);
        for (x, xd, xdd) in sample_states(&nominal, 67).into_iter().skip(60) {
            let y = regressor(&model, &x, &xd, &xdd, None).unwrap().y;
            let full = &y * &pi;
            let reduced = base.columns(&y) * &pi_b;
            let scale = full.abs().max();
            let d = (full - reduced).abs().max() / scale;
            assert!(d < REGRESSOR_RELATIVE, "{name}: W₁ π_b off by {d:e}");
        }
        // A mass at each platform joint is a point mass of the platform: the link's (6-PUS,
        // 6-RUS) or the piston's (6-UPS) mass adds six times to the platform's.
        let joint_mass = match model.kind() {
            pardyn::LegKind::Ups => "piston.mass",
            _ => "link.mass",
        };
        let j = index(&base.names, joint_mass);
        let d = base.dependent.iter().position(|&k| k == j).unwrap_or_else(|| panic!("{name}: {joint_mass}"));
        let coefficient = base.k[(0, d)];
        assert!((coefficient - 6.0).abs() < 1e-9, "{name}: platform.mass + {coefficient} {joint_mass}");
        // Its first moment: Σ p_i, and the inertia: Σ (|p_i|² 𝟙 − p_i p_iᵀ), the same point masses.
        let sum_p: Vector3<f64> = (0..6).map(|i| model.platform_point(i)).sum();
        for (axis, value) in sum_p.iter().enumerate() {
            let c = base.k[(1 + axis, d)];
            assert!(
                (c - value).abs() < 1e-9 * sum_p.norm().max(1.0),
                "{name}: first moment {axis}: {c} vs {value}"
            );
        }
        let tensor: Matrix3<f64> = (0..6)
            .map(|i| {
                let p = model.platform_point(i);
                Matrix3::identity() * p.norm_squared() - p * p.transpose()
            })
            .sum();
        let c = base.k[(4, d)];
        assert!(
            (c - tensor[(0, 0)]).abs() < 1e-9 * tensor.norm(),
            "{name}: inertia_xx {c} vs {}",
            tensor[(0, 0)]
        );
        // And the expression the program prints names it.
        assert!(base.expression(0).contains(&format!("+ 6 {joint_mass}")), "{}", base.expression(0));
    }
}

#[test]
fn a_cylinder_turning_about_its_base_joint_has_no_mass_parameter() {
    // A 6-UPS cylinder moves its centre of mass only through its first moment: changing its
    // mass alone (first moment and inertia about the joint fixed) leaves τ unchanged.
    let nominal = Model::preset("gough-stewart").unwrap();
    let mut spec = nominal.spec().clone();
    let c = spec.cylinder.as_mut().unwrap();
    let (m, e, i) = (c.mass.unwrap(), c.com_offset.unwrap(), c.inertia.unwrap());
    let (h, j) = (m * e, i[1] + m * e * e);
    let m2 = 2.0 * m;
    let e2 = h / m2;
    let perp = j - m2 * e2 * e2;
    c.mass = Some(m2);
    c.com_offset = Some(e2);
    c.inertia = Some([i[0], perp, perp]);
    let other = Model::from_spec(&spec).unwrap();
    let pi = standard_parameters(&other);
    let names = names(other.kind());
    assert!(!names.iter().any(|n| n == "cylinder.mass"));
    let first_moment = pi[index(&names, "cylinder.first_moment")];
    assert!((first_moment - h).abs() < 1e-15 * h.abs().max(1.0));
    for (x, xd, xdd) in sample_states(&nominal, 6) {
        let a = inverse_dynamics_fast(&nominal, &x, &xd, &xdd, None).unwrap();
        let b = inverse_dynamics_fast(&other, &x, &xd, &xdd, None).unwrap();
        assert!((a - b).abs().max() / a.abs().max() < REGRESSOR_RELATIVE);
    }
}

/// Coefficients of K through a change of the parameters' units, as the dimensionless coefficients of
/// unit columns relative to the largest of their row: rounding of a least-squares solve of
/// well-scaled columns.
const UNIT_CHANGE_RELATIVE: f64 = 1e-9;

/// The base parameters do not depend on the units of the parameters: the regressor's columns
/// scaled by factors from 1e-9 to 1e9 (a model in other units, or parameters of very different
/// sizes: a servo's 1e-9 kg·m² rotor beside a cockpit's 600 kg) give the same grouping, and K
/// transforms as the units do, K' = D₁⁻¹ K D₂. A rank test or a zero test made absolute groups
/// differently at some scale.
#[test]
fn the_grouping_is_the_same_in_any_units_of_the_parameters() {
    for preset in ["gough-stewart", "servo-hexapod", "hexaglide"] {
        let mut spec = Model::preset(preset).unwrap().spec().clone();
        spec.friction = Some(FrictionSpec {
            viscous: Some(PerActuator::All(1.0)),
            coulomb: Some(PerActuator::All(1.0)),
            offset: Some(PerActuator::All(1.0)),
            velocity_scale: None,
        });
        let model = Model::from_spec(&spec).unwrap();
        let states = sample_states(&model, 40);
        let n = names(model.kind()).len();
        let mut w = nalgebra::DMatrix::zeros(6 * states.len(), n);
        for (s, (x, xd, xdd)) in states.iter().enumerate() {
            w.view_mut((6 * s, 0), (6, n)).copy_from(&regressor(&model, x, xd, xdd, None).unwrap().y);
        }
        let base = pardyn::identification::base::from_stacked(names(model.kind()), &w);
        assert!(!base.dependent.is_empty(), "{preset}: some parameters group");
        // Deterministic factors spread over eighteen decades.
        let d: Vec<f64> = (0..n).map(|c| 10f64.powf(9.0 * ((c as f64 * 2.399).sin()))).collect();
        let scaled = nalgebra::DMatrix::from_fn(w.nrows(), n, |r, c| w[(r, c)] * d[c]);
        let other = pardyn::identification::base::from_stacked(names(model.kind()), &scaled);
        assert_eq!(other.independent, base.independent, "{preset}: the same leading parameters");
        assert_eq!(other.dependent, base.dependent, "{preset}: the same grouped parameters");
        // In the new units π' = D⁻¹ π: K'_jk = K_jk d_dep(k) / d_ind(j). Compared as the
        // dimensionless coefficients of the unit columns, K_jk ‖w_ind(j)‖ / ‖w_dep(k)‖, against
        // the largest of their row (the solve's rounding is relative to the row, not the entry).
        let norm = |c: usize| Some(w.column(c).norm()).filter(|n| *n > 0.0).unwrap_or(1.0);
        for j in 0..base.independent.len() {
            let (lead, unit) =
                (base.independent[j], |k: usize| norm(base.independent[j]) / norm(base.dependent[k]));
            let row: Vec<(f64, f64)> = (0..base.dependent.len())
                .map(|k| {
                    let expected = base.k[(j, k)] * d[base.dependent[k]] / d[lead];
                    let to_unit = unit(k) * d[lead] / d[base.dependent[k]];
                    (other.k[(j, k)] * to_unit, expected * to_unit)
                })
                .collect();
            let largest = row.iter().fold(1f64, |m, (_, e)| m.max(e.abs()));
            for (k, (got, expected)) in row.iter().enumerate() {
                assert!(
                    (got - expected).abs() <= UNIT_CHANGE_RELATIVE * largest,
                    "{preset}: K[{j},{k}] in unit columns {got:e} in the new units, {expected:e} expected"
                );
            }
        }
    }
}

/// The samples the fit uses carry the log's forces and wrench of their own instants: a log whose
/// τ and wrench columns are known functions of time (a linear ramp per column), prepared with
/// forces sampled at the instant and held from it; every kept sample's τ is f(t) (sampled) or
/// (f(t − Δt) + f(t))/2 (held), and its wrench g(t), each to rounding of the ramp's value.
#[test]
fn prepared_samples_carry_the_forces_and_wrench_of_their_instants() {
    use pardyn::identification::{ForceTiming, Settings, prepare};
    let model = Model::preset("gough-stewart").unwrap();
    let dt = 1e-3;
    let f = |t: f64| Vector6::from_fn(|i, _| 100.0 * (i as f64 + 1.0) + 37.0 * t * (i as f64 + 1.0));
    let g = |t: f64| Vector6::from_fn(|i, _| -5.0 * (i as f64 + 1.0) + 11.0 * t * (i as f64 + 2.0));
    let mut log = smooth_log(&model, 3000, dt);
    log.tau = log.t.iter().map(|&t| f(t)).collect();
    log.wrench = Some(log.t.iter().map(|&t| g(t)).collect());
    // A ramp's value to a few ulps of its size (the times are k·Δt, rebuilt here as the log's).
    let close = |a: &Vector6<f64>, b: &Vector6<f64>| (a - b).amax() <= 1e-12 * b.amax();
    for forces in [ForceTiming::Sampled, ForceTiming::Held] {
        let samples = prepare(&model, &log, &Settings { forces, ..Settings::default() }).unwrap();
        assert!(samples.t.len() > 100, "{} samples kept", samples.t.len());
        let wrench = samples.wrench.as_ref().expect("the log's wrench is carried");
        for (j, &t) in samples.t.iter().enumerate() {
            let expected = match forces {
                ForceTiming::Sampled => f(t),
                ForceTiming::Held => (f(t - dt) + f(t)) * 0.5,
            };
            assert!(
                close(&samples.tau[j], &expected),
                "{forces:?} at t = {t}: τ {:?}, expected {expected:?}",
                samples.tau[j]
            );
            assert!(close(&wrench[j], &g(t)), "at t = {t}: wrench {:?}, expected {:?}", wrench[j], g(t));
        }
    }
}

/// The motion's filter against the raw differences of a smooth log: at 20 Hz its gain on these
/// 1 Hz motions is 1 to 1e-9, but the RMS speed it takes is over the trimmed interior only; the
/// reversal band is judged within 10 % of it.
const REVERSAL_JUDGED: f64 = 0.1;

/// The samples the fit leaves out near an actuator's reversal are those and only those: on a
/// smooth log of the Gough–Stewart (each actuator reversing a few times), every kept sample has
/// each actuator's speed — central differences of the log's own q, no kinematics — at least the
/// band (15 %) of its RMS speed, and every sample left out between the first and the last kept
/// has some actuator below it (each within 10 %); some are left out.
#[test]
fn the_samples_near_a_reversal_are_left_out() {
    use pardyn::identification::{Settings, prepare};
    let model = Model::preset("gough-stewart").unwrap();
    let dt = 1e-3;
    let log = smooth_log(&model, 3000, dt);
    let settings = Settings::default();
    let samples = prepare(&model, &log, &settings).unwrap();
    let index = |t: f64| (t / dt).round() as usize;
    let (first, last) = (index(samples.t[0]), index(*samples.t.last().unwrap()));
    let speed = |k: usize| (log.q[k + 1] - log.q[k - 1]) / (2.0 * dt);
    let rms = ((first..=last).map(|k| speed(k).map(|v| v * v)).sum::<Vector6<f64>>()
        / (last - first + 1) as f64)
        .map(f64::sqrt);
    let band = rms * settings.reversal_band;
    let kept: std::collections::HashSet<usize> = samples.t.iter().map(|&t| index(t)).collect();
    let mut left_out = 0;
    for k in first..=last {
        let v = speed(k).abs();
        if kept.contains(&k) {
            assert!(
                (0..6).all(|i| v[i] >= (1.0 - REVERSAL_JUDGED) * band[i]),
                "t = {}: kept with speeds {v:?}, band {band:?}",
                log.t[k]
            );
        } else {
            left_out += 1;
            assert!(
                (0..6).any(|i| v[i] <= (1.0 + REVERSAL_JUDGED) * band[i]),
                "t = {}: left out with speeds {v:?}, band {band:?}",
                log.t[k]
            );
        }
    }
    assert!(left_out > 50 && kept.len() > 500, "{left_out} left out, {} kept", kept.len());
}

/// A noise-free log of `n` samples every `dt` of `model` moving smoothly about home (1 Hz
/// motions of a few centimetres), its forces constant.
fn smooth_log(model: &Model, n: usize, dt: f64) -> pardyn::identification::Log {
    let home = model.home_pose();
    let mut log = pardyn::identification::Log::default();
    for k in 0..n {
        let t = k as f64 * dt;
        let w = std::f64::consts::TAU * 0.7 * t;
        let x = home
            + Vector6::new(
                0.02 * w.sin(),
                0.015 * (1.3 * w).cos(),
                0.01 * (0.8 * w).sin(),
                0.02 * w.cos(),
                0.0,
                0.0,
            );
        log.t.push(t);
        log.q.push(pardyn::inverse_kinematics(model, &x).unwrap());
        log.tau.push(Vector6::repeat(100.0));
    }
    log
}

/// A log longer than `MAX_SAMPLES` is decimated evenly to at most that many samples: 25,000
/// samples give at most 20,000, every kept sample on the same stride of the log.
#[test]
fn a_long_log_is_decimated_to_the_most_samples_the_fit_uses() {
    use pardyn::identification::estimate::MAX_SAMPLES;
    use pardyn::identification::{Settings, prepare};
    let model = Model::preset("gough-stewart").unwrap();
    let dt = 1e-3;
    let n = MAX_SAMPLES + MAX_SAMPLES / 4;
    let samples = prepare(&model, &smooth_log(&model, n, dt), &Settings::default()).unwrap();
    assert!(samples.t.len() <= MAX_SAMPLES, "{} samples of {n}", samples.t.len());
    let index: Vec<usize> = samples.t.iter().map(|t| (t / dt).round() as usize).collect();
    let stride = n.div_ceil(MAX_SAMPLES);
    assert!(
        index.windows(2).all(|w| (w[1] - w[0]).is_multiple_of(stride)),
        "the kept samples off a stride of {stride}"
    );
    assert!(samples.t.len() > MAX_SAMPLES / 4, "{} samples kept", samples.t.len());
}
