//! The identification proof on every type: a "true" robot that differs from the nominal model
//! (payload +30 % with an offset centre of mass, leg bodies −20 %, friction the nominal model
//! lacks) follows an exciting trajectory under computed-torque control; its log is recorded with
//! realistic sensors (encoders of 1 µm or 0.001°, force noise of 1 % of the peak); identification
//! from the nominal model recovers the determined base parameters within their stated standard
//! deviations, and the identified model predicts the forces of another trajectory to within twice
//! the noise level. Every type passes it whole.

use nalgebra::Vector6;
use pardyn::identification::{Log, Settings, base_parameters, identify, prepare, standard_parameters};
use pardyn::model::{FrictionSpec, PerActuator};
use pardyn::simulate::{ComputedTorque, Config, Environment, FreeSpace, Integrator, State, simulate};
use pardyn::trajectory::{Fourier, Trajectory};
use pardyn::{LegKind, Model, inverse_dynamics_fast};
use rand::{RngExt, SeedableRng, rngs::StdRng};

/// Force noise: 1 % of each actuator's peak force (the sensor).
const FORCE_NOISE: f64 = 0.01;
/// Encoder resolution: 1 µm, or 0.001° for a 6-RUS.
const ENCODER_LINEAR: f64 = 1e-6;
const ENCODER_ANGULAR: f64 = 0.001 * std::f64::consts::PI / 180.0;
/// A determined base parameter is recovered within this many of its standard deviations (a 3σ
/// band: a correct estimate leaves it with probability 0.3 %).
const SIGMAS: f64 = 3.0;
/// The identified model predicts held-out forces to within this multiple of the noise (RMS).
const PREDICTION_NOISE_MULTIPLE: f64 = 2.0;
/// The excitation must determine at least this many base parameters (of 30–33) to 10 %: the
/// platform's mass, first moments and principal inertias and a friction term per actuator.
const MIN_DETERMINED: usize = 10;
/// Log rate, Hz.
const RATE: f64 = 1000.0;

/// The "true" robot: the nominal with a heavier, offset payload, lighter leg bodies and friction.
fn true_robot(nominal: &Model) -> Model {
    let mut spec = nominal.with_platform_scaled(1.3).unwrap().spec().clone();
    let ell = nominal.mechanism().characteristic_length;
    let p = spec.platform.as_mut().unwrap();
    let c = p.com.unwrap_or([0.0; 3]);
    p.com = Some([c[0] + 0.08 * ell, c[1] - 0.05 * ell, c[2] + 0.1 * ell]);
    for l in spec.link.iter_mut() {
        l.mass = l.mass.map(|m| 0.8 * m);
        l.inertia = l.inertia.map(|i| i.map(|v| 0.8 * v));
    }
    for a in spec.actuator.iter_mut() {
        a.mass = a.mass.map(|m| 0.8 * m);
    }
    for b in [spec.cylinder.as_mut(), spec.piston.as_mut()].into_iter().flatten() {
        b.mass = b.mass.map(|m| 0.8 * m);
        b.inertia = b.inertia.map(|i| i.map(|v| 0.8 * v));
    }
    for c in spec.crank.iter_mut() {
        c.mass = c.mass.map(|m| 0.8 * m);
        c.inertia = c.inertia.map(|j| 0.8 * j);
    }
    // Friction of a few percent of the static force, per actuator; offsets of alternating sign
    // (a yaw moment, which gravity never makes), so that the physical fit must leave some of
    // them negative.
    let weight = nominal.moving_mass() * 9.81 / 6.0;
    let arm = if nominal.kind() == LegKind::Rus { ell } else { 1.0 };
    let speed = if nominal.kind() == LegKind::Rus { 1.0 } else { ell };
    let f = |base: [f64; 6], scale: f64| PerActuator::Each(base.map(|v| v * scale));
    spec.friction = Some(FrictionSpec {
        viscous: Some(f([0.5, 0.6, 0.4, 0.55, 0.45, 0.5], weight * arm / speed)),
        coulomb: Some(f([0.04, 0.05, 0.03, 0.045, 0.035, 0.04], weight * arm)),
        offset: Some(f([0.04, -0.05, 0.03, -0.035, 0.045, -0.03], weight * arm)),
        // The default scale, which the nominal model (no [friction] section) also uses.
        velocity_scale: None,
    });
    Model::from_spec(&spec).unwrap()
}

/// An exciting trajectory: five harmonics of a 5 s period per coordinate, starting at home, with
/// amplitudes that keep it inside half the task workspace.
fn excitation(model: &Model, seed: u64, periods: f64) -> Fourier {
    let [radius, angle] = pardyn::task_space::task_workspace(model);
    let mut rng = StdRng::seed_from_u64(seed);
    let (period, harmonics) = (5.0, 5);
    let w = std::f64::consts::TAU / period;
    let amp = Vector6::new(radius, radius, radius, angle, angle, angle) * (0.5 / 3f64.sqrt());
    let mut a = vec![];
    let mut b = vec![];
    for k in 1..=harmonics {
        // Σ_k (|a| + |b|)/(k ω) ≤ amp per coordinate.
        let coef = |rng: &mut StdRng| {
            Vector6::from_fn(|j, _| {
                amp[j] * (k as f64 * w) * rng.random_range(-1.0..1.0) / (2.0 * harmonics as f64)
            })
        };
        a.push(coef(&mut rng));
        b.push(coef(&mut rng));
    }
    Fourier::through(model.home_pose(), period, a, b, periods * period)
}

/// A standard normal draw (Box–Muller).
fn normal(rng: &mut StdRng) -> f64 {
    let (u, v): (f64, f64) = (rng.random_range(f64::EPSILON..1.0), rng.random_range(0.0..1.0));
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// The true robot follows `trajectory` under computed torque (nominal model); the log as its
/// sensors record it, and the force noise level per actuator.
fn record(nominal: &Model, plant: &Model, trajectory: &Fourier, seed: u64) -> (Log, Vector6<f64>) {
    record_in(nominal, plant, trajectory, seed, &FreeSpace)
}

/// `record` with the platform in `environment`; the log has the wrench a force/torque sensor
/// between the platform and the environment measures (its noise 1 % of the wrench's peak).
fn record_in(
    nominal: &Model,
    plant: &Model,
    trajectory: &Fourier,
    seed: u64,
    environment: &dyn Environment,
) -> (Log, Vector6<f64>) {
    let run = run_in(nominal, plant, trajectory, environment);
    (sensed(plant, &run, seed), run.sigma)
}

/// The true robot's run: its records and the force noise per actuator of its sensors.
struct Run {
    records: Vec<pardyn::simulate::Record>,
    sigma: Vector6<f64>,
}

/// The true robot follows `trajectory` under computed torque (nominal model) in `environment`.
fn run_in(nominal: &Model, plant: &Model, trajectory: &Fourier, environment: &dyn Environment) -> Run {
    let mut controller =
        ComputedTorque { model: nominal.clone(), kp: Vector6::repeat(400.0), kd: Vector6::repeat(40.0) };
    let s0 = trajectory.sample(0.0);
    let config = Config {
        duration: trajectory.duration(),
        control_period: 1.0 / RATE,
        integrator: Integrator::Rk4 { step: 0.25 / RATE },
        force_limit: None,
    };
    let outcome = simulate(
        plant,
        trajectory,
        &mut controller,
        environment,
        State { x: s0.x, x_dot: s0.x_dot },
        &config,
        &mut |_| {},
    );
    assert!(outcome.stop.is_none(), "the true robot follows the excitation: {:?}", outcome.stop);
    let peak = outcome.records.iter().fold(Vector6::zeros(), |m: Vector6<f64>, r| m.sup(&r.tau.abs()));
    Run { records: outcome.records, sigma: peak * FORCE_NOISE }
}

/// The run as the sensors record it, their noise drawn from `seed`.
fn sensed(plant: &Model, run: &Run, seed: u64) -> Log {
    let resolution = if plant.kind() == LegKind::Rus { ENCODER_ANGULAR } else { ENCODER_LINEAR };
    let sigma = run.sigma;
    let mut rng = StdRng::seed_from_u64(seed);
    let mut gauss = move || normal(&mut rng);
    // The force/torque sensor's noise from its own generator: the actuators' noise is the same
    // draw with and without a sensor.
    let mut sensor_rng = StdRng::seed_from_u64(seed ^ 0x5e5);
    let mut sensor = move || normal(&mut sensor_rng);
    let wrench_peak = run.records.iter().fold(0f64, |m, r| m.max(r.wrench.abs().max()));
    let mut log = Log::default();
    let mut wrenches = vec![];
    for r in &run.records {
        log.t.push(r.t);
        log.q.push(r.l.map(|q| (q / resolution).round() * resolution));
        log.tau.push(r.tau + Vector6::from_fn(|i, _| sigma[i] * gauss()));
        wrenches.push(r.wrench + Vector6::from_fn(|_, _| FORCE_NOISE * wrench_peak * sensor()));
    }
    log.wrench = (wrench_peak > 0.0).then_some(wrenches);
    log
}

/// The fit's predicted forces against the identified model's own inverse dynamics at the fit's
/// samples, the model read back from its file: Y(x, ẋ, ẍ) π̂ is τ(π̂) exactly (the forces are
/// linear in the parameters), so rounding of the 6n × p product and the file's shortest
/// round-trip numbers, relative to the peak force.
const PREDICTION_IDENTITY: f64 = 1e-9;

/// The identification's predicted forces and RMS residuals (the report's and the summary's)
/// against the identified model file's inverse dynamics at the samples the fit used, with the
/// sensor's wrench where the log has one: a parameter written into the wrong key of the model,
/// or a residual taken from the wrong column, moves them.
fn check_predictions(name: &str, id: &pardyn::identification::Identification) {
    let model = Model::from_toml(&id.model.spec().to_toml()).unwrap();
    let peak = id.samples.tau.iter().map(|t| t.amax()).fold(0.0, f64::max);
    let mut sum = Vector6::zeros();
    for (k, (x, xd, xdd)) in id.samples.states.iter().enumerate() {
        let wrench = id.samples.wrench.as_ref().map(|w| &w[k]);
        let tau = inverse_dynamics_fast(&model, x, xd, xdd, wrench).unwrap();
        assert!(
            (tau - id.predicted[k]).amax() <= PREDICTION_IDENTITY * peak,
            "{name}: sample {k}: the fit predicts {:?}, the identified model {tau:?}",
            id.predicted[k]
        );
        sum += (id.samples.tau[k] - tau).map(|v| v * v);
    }
    let rms = (sum / id.samples.t.len() as f64).map(f64::sqrt);
    assert!(
        (rms - id.residual_rms).amax() <= PREDICTION_IDENTITY * peak,
        "{name}: RMS residuals {:?} reported, {rms:?} from the identified model",
        id.residual_rms
    );
}

/// Identification of `preset`'s true robot; every determined base parameter is checked against
/// the truth. Returns the nominal model, the true robot and the identified model.
fn recover(preset: &str) -> (Model, Model, Model) {
    let nominal = Model::preset(preset).unwrap();
    let plant = true_robot(&nominal);
    let (log, _) = record(&nominal, &plant, &excitation(&nominal, 7, 3.0), 11);
    let samples = prepare(&nominal, &log, &Settings::default()).unwrap();
    let id = identify(&nominal, samples).unwrap();
    check_predictions(preset, &id);
    // The true base parameters, from the true robot's standard parameters (the base set is
    // structural: the same combinations for the nominal and the true robot).
    let base = base_parameters(&plant, &pardyn::effort::sample_states(&plant, 60)).unwrap();
    assert_eq!(base.independent, id.base.independent, "{preset}: the same base set");
    let truth = id.base.of(&standard_parameters(&plant));
    let mut determined = 0;
    for (j, e) in id.estimates.iter().enumerate() {
        if !e.determined {
            continue;
        }
        determined += 1;
        let off = (e.estimate - truth[j]).abs();
        assert!(
            off <= SIGMAS * e.std,
            "{preset}: {} = {} ± {} but truly {} ({:.1} σ off)",
            e.expression,
            e.estimate,
            e.std,
            truth[j],
            off / e.std
        );
    }
    assert!(determined >= MIN_DETERMINED, "{preset}: only {determined} of {} determined", id.estimates.len());
    // The physical model's friction (a fit of its own, bounded where friction must be ≥ 0),
    // each term within `SIGMAS` of the truth by its base estimate's deviation: the offsets, of
    // either sign, are free.
    let truth = plant.spec().friction.clone().unwrap();
    let physical = id.model.spec().friction.clone().unwrap();
    for (term, t, p) in [
        ("viscous", truth.viscous, physical.viscous),
        ("coulomb", truth.coulomb, physical.coulomb),
        ("offset", truth.offset, physical.offset),
    ] {
        let (t, p) = (t.unwrap().values(), p.map_or([0.0; 6], PerActuator::values));
        for i in 0..6 {
            let name = format!("friction.{term}{}", i + 1);
            // The RCID's offsets are not base parameters of their own.
            let Some(e) = id.estimates.iter().find(|e| e.expression == name) else { continue };
            assert!(
                (p[i] - t[i]).abs() <= SIGMAS * e.std,
                "{preset}: the physical model's {name} = {} but truly {} (± {})",
                p[i],
                t[i],
                e.std
            );
        }
    }
    (nominal, plant, id.model)
}

/// The RMS error per actuator of `identified` and of `nominal` on another trajectory of the true
/// robot, against the raw measured forces, and the force noise there.
fn held_out(
    nominal: &Model,
    plant: &Model,
    identified: &Model,
) -> (Vector6<f64>, Vector6<f64>, Vector6<f64>) {
    // Another trajectory, predicted by the identified model against the raw measured forces.
    let (held_out, sigma) = record(nominal, plant, &excitation(nominal, 23, 2.0), 29);
    let samples = prepare(nominal, &held_out, &Settings::default()).unwrap();
    let rms = |model: &Model| -> Vector6<f64> {
        let mut sum = Vector6::zeros();
        for (t, (x, xd, xdd)) in samples.t.iter().zip(&samples.states) {
            let k = (t * RATE).round() as usize;
            let tau = inverse_dynamics_fast(model, x, xd, xdd, None).unwrap();
            sum += (tau - held_out.tau[k]).map(|v| v * v);
        }
        (sum / samples.t.len() as f64).map(f64::sqrt)
    };
    (rms(identified), rms(nominal), sigma)
}

/// The whole proof: parameters recovered, held-out forces within twice the noise.
fn prove(preset: &str) {
    let (nominal, plant, identified) = recover(preset);
    let (identified, nominal_rms, sigma) = held_out(&nominal, &plant, &identified);
    for i in 0..6 {
        assert!(
            identified[i] <= PREDICTION_NOISE_MULTIPLE * sigma[i],
            "{preset}: actuator {}: the identified model is off by {:.4} RMS, noise {:.4} (the nominal: {:.4})",
            i + 1,
            identified[i],
            sigma[i],
            nominal_rms[i]
        );
    }
    assert!(nominal_rms.max() > identified.max(), "{preset}: identification improves on the nominal model");
}

#[test]
fn identification_recovers_a_gough_stewart_platform() {
    prove("gough-stewart");
}

#[test]
fn identification_recovers_a_hexaglide() {
    prove("hexaglide");
}

#[test]
fn identification_recovers_a_servo_hexapod() {
    prove("servo-hexapod");
}

#[test]
fn identification_recovers_the_rcid() {
    prove("rcid");
}

/// A soft tether between the platform and the ground: a spring and damper towards home on the
/// position and on the orientation angles, [F; M] = −K (x − x_home) − C ẋ, strong enough that
/// its wrench is a fifth of the actuators' forces.
struct Tether {
    home: Vector6<f64>,
    stiffness: Vector6<f64>,
    damping: Vector6<f64>,
}

impl Environment for Tether {
    fn wrench(&self, x: &Vector6<f64>, x_dot: &Vector6<f64>) -> Vector6<f64> {
        -(self.stiffness.component_mul(&(x - self.home)) + self.damping.component_mul(x_dot))
    }
}

/// Identification from a log with a force/torque sensor: the Gough–Stewart platform tethered by a
/// spring–damper whose wrench the log records. With the wrench every determined base parameter is
/// recovered within 3σ; the same log without it leaves the tether's forces to the parameters,
/// and some estimate is many σ off (13 σ).
#[test]
fn identification_takes_the_measured_wrench_into_account() {
    let nominal = Model::preset("gough-stewart").unwrap();
    let plant = true_robot(&nominal);
    let [radius, angle] = pardyn::task_space::task_workspace(&nominal);
    let weight = nominal.moving_mass() * 9.81;
    // A fifth of the weight at half the workspace's radius and angle.
    let (k, k_r) = (0.2 * weight / (0.5 * radius), 0.2 * weight * 0.3 / (0.5 * angle));
    let tether = Tether {
        home: nominal.home_pose(),
        stiffness: Vector6::new(k, k, k, k_r, k_r, k_r),
        damping: Vector6::new(k, k, k, k_r, k_r, k_r) * 0.02,
    };
    let (log, _) = record_in(&nominal, &plant, &excitation(&nominal, 7, 3.0), 11, &tether);
    assert!(log.wrench.is_some(), "the log has the sensor's wrench");
    let truth_of = |id: &pardyn::identification::Identification| id.base.of(&standard_parameters(&plant));
    let worst_sigmas = |log: &Log| {
        let id = identify(&nominal, prepare(&nominal, log, &Settings::default()).unwrap()).unwrap();
        check_predictions("the tethered gough-stewart", &id);
        let truth = truth_of(&id);
        id.estimates
            .iter()
            .enumerate()
            .filter(|(_, e)| e.determined)
            .map(|(j, e)| (e.estimate - truth[j]).abs() / e.std)
            .fold(0f64, f64::max)
    };
    let with = worst_sigmas(&log);
    assert!(with <= SIGMAS, "with the wrench: an estimate {with:.1} σ off");
    let without = worst_sigmas(&Log { wrench: None, ..log.clone() });
    // Measured: 13.3 σ (the parameters absorb part of the tether's position-dependent force).
    assert!(
        without > 2.0 * SIGMAS,
        "without the wrench the tether must bias the estimates: only {without:.1} σ"
    );
}

/// Independent noise draws of the Monte Carlo below: the sample standard deviation of an estimate
/// over n draws is within about ±1/√(2(n − 1)) of the true one, ±15 % at one σ for n = 24.
const DRAWS: u64 = 24;

/// The reported standard deviation against the spread of the estimates over the draws: each
/// determined parameter's ratio within this band, the spread's sampling error at 24 draws at
/// three σ (±45 %) and a little more. Measured: 0.65 to 1.56.
const SPREAD_RATIO: [f64; 2] = [0.5, 1.9];

/// The median of those ratios. Its sampling error is not much smaller than one ratio's: every
/// parameter's spread is over the same 24 draws. Measured 0.82 here, and 0.94 (0.85 to 1.10) over
/// 96 draws, once: the reported σ about 6 % below the spread. Reported standard deviations off by
/// more than 30 % on the whole leave it (with the lag window dropped, a parameter falls below the
/// band of each, and the median to 0.62 with 12 draws).
const MEDIAN_SPREAD_RATIO: [f64; 2] = [0.7, 1.4];

/// The identification's standard deviations against a Monte Carlo of the noise: one run of the
/// true Gough–Stewart robot, its log recorded `DRAWS` times with independent force noise (the
/// encoders' rounding is the same each time), each identified; each determined base parameter's
/// spread of estimates over the draws against the mean of its reported standard deviations.
#[test]
fn the_reported_standard_deviations_are_the_spread_of_the_estimates_over_noise_draws() {
    let nominal = Model::preset("gough-stewart").unwrap();
    let plant = true_robot(&nominal);
    let run = run_in(&nominal, &plant, &excitation(&nominal, 7, 3.0), &FreeSpace);
    let ids: Vec<_> = (0..DRAWS)
        .map(|k| {
            let samples = prepare(&nominal, &sensed(&plant, &run, 1000 + k), &Settings::default()).unwrap();
            identify(&nominal, samples).unwrap()
        })
        .collect();
    let n = DRAWS as f64;
    let mut ratios = vec![];
    for j in 0..ids[0].estimates.len() {
        if !ids.iter().all(|id| id.estimates[j].determined) {
            continue;
        }
        let values: Vec<f64> = ids.iter().map(|id| id.estimates[j].estimate).collect();
        let mean = values.iter().sum::<f64>() / n;
        let spread = (values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0)).sqrt();
        let reported = ids.iter().map(|id| id.estimates[j].std).sum::<f64>() / n;
        let ratio = reported / spread;
        println!(
            "{}: spread {spread:.3e}, reported {reported:.3e}, ratio {ratio:.2}",
            ids[0].estimates[j].expression
        );
        ratios.push((ratio, ids[0].estimates[j].expression.clone()));
    }
    assert!(ratios.len() >= MIN_DETERMINED, "only {} parameters determined in every draw", ratios.len());
    for (ratio, name) in &ratios {
        assert!(
            (SPREAD_RATIO[0]..=SPREAD_RATIO[1]).contains(ratio),
            "{name}: reported σ / spread over the draws = {ratio:.2}"
        );
    }
    let mut sorted: Vec<f64> = ratios.iter().map(|r| r.0).collect();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    println!("median {median:.3}, range {:.2}..{:.2}", sorted[0], sorted[sorted.len() - 1]);
    assert!(
        (MEDIAN_SPREAD_RATIO[0]..=MEDIAN_SPREAD_RATIO[1]).contains(&median),
        "the median of reported σ / spread is {median:.2}"
    );
}
