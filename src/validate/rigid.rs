//! `ryushi validate rigid`: rigid bodies with energy-tracking impulse contacts against their
//! analytic answers (issue 7; NOTES §4.7). The dry-contact benchmarks (no fluid):
//!
//! - `restitution`: a disc dropped on the floor with e = 0.5 rebounds at e times its impact
//!   speed, and each bounce is e² as high as the one before;
//! - `two_point_energy`, `two_point_spin`: a flat bar hitting the floor flat with e = 1 (its
//!   whole lower face touches at once) keeps its kinetic energy and does not spin;
//! - `slope_stick`, `slope_slide`: a block on a slope of angle θ (gravity tilted by θ over a
//!   flat floor, the same problem in the slope's frame) sticks for tan θ < μ and slides with
//!   acceleration g (sin θ − μ cos θ) otherwise;
//! - `stack_drift`: five boxes stacked on the floor stay at rest.

use crate::rigid::{ContactTable, Motion, Plane, RigidBody, RigidSystem, Shape};
use crate::{Error, Result};
use nalgebra::{SVector, Vector3};
use serde::Serialize;

/// One benchmark result.
#[derive(Debug, Clone, Serialize)]
pub struct RigidResult {
    /// Benchmark name (see the module documentation).
    pub name: String,
    /// What was measured.
    pub measured: f64,
    /// The analytic answer.
    pub expected: f64,
    /// Largest relative difference among resolutions (falling bodies), when measured.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spread: Option<f64>,
    /// Extra numbers: what they are and their values.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub details: Vec<(String, f64)>,
}

impl RigidResult {
    pub(crate) fn new(name: &str, measured: f64, expected: f64) -> Self {
        RigidResult {
            name: name.to_string(),
            measured,
            expected,
            spread: None,
            details: Vec::new(),
        }
    }
}

/// Settings of the dry benchmarks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DryConfig {
    /// Particles across the disc diameter / the bar and block heights scale with it.
    pub resolution: usize,
    /// Time step (s).
    pub dt: f64,
    /// Simulated time of the stack test (s; the issue asks for 2 s).
    pub stack_time: f64,
    /// Simulated time of the slope tests (s; 1 s).
    pub slope_time: f64,
}

impl Default for DryConfig {
    fn default() -> Self {
        DryConfig {
            resolution: 20,
            dt: 1e-4,
            stack_time: 2.0,
            slope_time: 1.0,
        }
    }
}

const G: f64 = 9.81;

fn floor(material: u16) -> Plane<2> {
    Plane {
        point: SVector::zeros(),
        normal: SVector::from([0.0, 1.0]),
        material,
    }
}

/// A free body of `shape` and density `density` at `position`, resolved at `dx`.
pub fn free_body<const D: usize>(
    shape: &Shape<D>,
    density: f64,
    dx: f64,
    position: SVector<f64, D>,
) -> Result<RigidBody<D>> {
    let props = shape.mass_properties(density);
    let particles = shape.particles(dx, &props.centre, f64::INFINITY)?;
    Ok(RigidBody::new(&props, particles, position, Motion::Free))
}

/// A disc of diameter 0.1 m at `resolution` particles across dropped from 0.5 m (its lowest
/// point) on the floor with e = 0.5: the rebound velocity ratio of the first impact (from the
/// contact impulse: v⁺ / (v⁺ − J/M)) and the ratios of successive bounce heights.
pub fn restitution(cfg: &DryConfig) -> Result<RigidResult> {
    let (d, e) = (0.1, 0.5);
    let dx = d / cfg.resolution as f64;
    let disc = free_body(
        &Shape::Ball { radius: 0.5 * d },
        1000.0,
        dx,
        SVector::from([0.0, 0.5 + 0.5 * d]),
    )?;
    let mut sys = RigidSystem::new(vec![disc], dx, SVector::from([0.0, -G]));
    sys.walls.push(floor(0));
    sys.laws = ContactTable::uniform(e, 0.0);
    let zero = [(SVector::zeros(), Vector3::zeros())];
    let mut first_ratio = None;
    let mut apexes = vec![0.5];
    let mut rising = false;
    let mut top = 0.0f64;
    while sys.time < 1.5 && apexes.len() < 4 {
        let r = sys.advance(cfg.dt, &zero)?;
        let b = &sys.bodies[0];
        let vy = b.velocity[1];
        if r.impulse[0][1] > 0.0 && vy > 0.0 && !rising {
            let before = vy - r.impulse[0][1] / b.mass;
            if first_ratio.is_none() {
                first_ratio = Some(vy / -before);
            }
            rising = true;
            top = 0.0;
        }
        if rising {
            top = top.max(b.position[1] - 0.5 * d);
            if vy < 0.0 {
                apexes.push(top);
                rising = false;
            }
        }
    }
    let ratio = first_ratio.ok_or_else(|| {
        Error::invalid("the restitution benchmark", "a disc that reaches the floor")
    })?;
    let mut res = RigidResult::new("restitution", ratio, e);
    for k in 1..apexes.len() {
        res.details.push((
            format!("bounce_{k}_height_ratio (expected e² = {})", e * e),
            apexes[k] / apexes[k - 1],
        ));
    }
    Ok(res)
}

/// A flat bar 0.2 m × 0.02 m hitting the floor flat at 1 m/s with e = 1 (no gravity, so the
/// kinetic energy before is the initial one): kinetic-energy ratio after/before and the angular
/// velocity after the bounce.
pub fn two_point(cfg: &DryConfig) -> Result<(RigidResult, RigidResult)> {
    let (l, t) = (0.2, 0.02);
    let dx = 0.1 / cfg.resolution as f64;
    let mut bar = free_body(
        &Shape::Box {
            size: SVector::from([l, t]),
        },
        1000.0,
        dx,
        SVector::from([0.0, 0.5 * t + 0.01]),
    )?;
    bar.velocity = SVector::from([0.0, -1.0]);
    let mut sys = RigidSystem::new(vec![bar], dx, SVector::zeros());
    sys.walls.push(floor(0));
    sys.laws = ContactTable::uniform(1.0, 0.0);
    let k0 = sys.kinetic_energy();
    let zero = [(SVector::zeros(), Vector3::zeros())];
    let mut bounced = false;
    while sys.time < 0.2 {
        sys.advance(cfg.dt, &zero)?;
        if sys.bodies[0].velocity[1] > 0.0 {
            bounced = true;
        }
        if bounced && sys.bodies[0].position[1] > 0.5 * t + 0.01 {
            break;
        }
    }
    if !bounced {
        return Err(Error::invalid(
            "the two-point benchmark",
            "a bar that bounces",
        ));
    }
    Ok((
        RigidResult::new("two_point_energy", sys.kinetic_energy() / k0, 1.0),
        RigidResult::new("two_point_spin", sys.bodies[0].angular_velocity[2], 0.0),
    ))
}

/// A block 0.1 m × 0.05 m with μ = 0.5 on a slope of angle `theta` (rad), released at rest:
/// its displacement along the slope over `cfg.slope_time` and its acceleration from a
/// least-squares fit of s(t) = ½ a t².
fn slope(cfg: &DryConfig, theta: f64, mu: f64) -> Result<(f64, f64)> {
    let dx = 0.05 / (cfg.resolution as f64 / 2.0).max(1.0);
    let h = 0.05;
    let block = free_body(
        &Shape::Box {
            size: SVector::from([0.1, h]),
        },
        2000.0,
        dx,
        SVector::from([0.0, 0.5 * h]),
    )?;
    let mut sys = RigidSystem::new(
        vec![block],
        dx,
        SVector::from([G * theta.sin(), -G * theta.cos()]),
    );
    sys.walls.push(floor(0));
    sys.laws = ContactTable::uniform(0.5, mu);
    let zero = [(SVector::zeros(), Vector3::zeros())];
    let (mut st2, mut t4) = (0.0, 0.0);
    while sys.time < cfg.slope_time - 0.5 * cfg.dt {
        sys.advance(cfg.dt, &zero)?;
        let s = sys.bodies[0].position[0];
        let t2 = 0.5 * sys.time * sys.time;
        st2 += s * t2;
        t4 += t2 * t2;
    }
    Ok((sys.bodies[0].position[0], st2 / t4))
}

/// Stick (θ = 20°, tan θ = 0.36 < μ = 0.5: sliding distance, expected 0) and slide (θ = 35°,
/// tan θ = 0.70 > μ: acceleration, expected g (sin θ − μ cos θ)).
pub fn slopes(cfg: &DryConfig) -> Result<(RigidResult, RigidResult)> {
    let mu = 0.5;
    let stick = 20f64.to_radians();
    let slide = 35f64.to_radians();
    let (s_stick, _) = slope(cfg, stick, mu)?;
    let (_, a) = slope(cfg, slide, mu)?;
    Ok((
        RigidResult::new("slope_stick", s_stick, 0.0),
        RigidResult::new("slope_slide", a, G * (slide.sin() - mu * slide.cos())),
    ))
}

/// Five boxes 0.1 m × 0.05 m stacked on the floor (e = 0.5, μ = 0.5), released at rest: the
/// largest displacement of any box over `cfg.stack_time`, in particle spacings.
pub fn stack(cfg: &DryConfig) -> Result<RigidResult> {
    let dx = 0.05 / (cfg.resolution as f64 / 2.0).max(1.0);
    let h = 0.05;
    let mut bodies = Vec::new();
    for k in 0..5 {
        bodies.push(free_body(
            &Shape::Box {
                size: SVector::from([0.1, h]),
            },
            2000.0,
            dx,
            SVector::from([0.0, (k as f64 + 0.5) * h]),
        )?);
    }
    let start: Vec<SVector<f64, 2>> = bodies.iter().map(|b| b.position).collect();
    let mut sys = RigidSystem::new(bodies, dx, SVector::from([0.0, -G]));
    sys.walls.push(floor(0));
    sys.laws = ContactTable::uniform(0.5, 0.5);
    let zero = vec![(SVector::zeros(), Vector3::zeros()); 5];
    let mut drift: f64 = 0.0;
    while sys.time < cfg.stack_time - 0.5 * cfg.dt {
        sys.advance(cfg.dt, &zero)?;
        for (b, x0) in sys.bodies.iter().zip(&start) {
            drift = drift.max((b.position - x0).norm());
        }
    }
    Ok(RigidResult::new("stack_drift", drift / dx, 0.0))
}

/// All dry-contact benchmarks.
pub fn run_dry(cfg: &DryConfig, log: &mut dyn FnMut(&str)) -> Result<Vec<RigidResult>> {
    let mut out = Vec::new();
    log("rigid: restitution (disc on the floor, e = 0.5)");
    out.push(restitution(cfg)?);
    log("rigid: two-point contact (flat bar, e = 1)");
    let (e, w) = two_point(cfg)?;
    out.push(e);
    out.push(w);
    log("rigid: block on a slope (μ = 0.5; 20° and 35°)");
    let (s, a) = slopes(cfg)?;
    out.push(s);
    out.push(a);
    log("rigid: stack of five boxes");
    out.push(stack(cfg)?);
    Ok(out)
}

/// What `ryushi validate rigid` runs.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidConfig {
    /// The dry-contact benchmarks' settings.
    pub dry: DryConfig,
    /// Whether to run the fluid benchmarks (floating box, falling bodies; off by default:
    /// they take minutes to hours, the dry ones seconds).
    pub fluid: bool,
    /// Only the benchmarks whose name starts with this (all when empty).
    pub only: String,
    /// Particles across the floating box's height.
    pub floating_resolution: usize,
    /// Simulated time of the floating box (s).
    pub floating_time: f64,
    /// Particles across the falling bodies (D/Δx), coarsest to finest.
    pub falling_resolutions: Vec<usize>,
    /// Simulated time of the falling bodies (s).
    pub falling_time: f64,
    /// Trajectory files (`falling_NAME.csv`, as [`run_rigid`] writes them) to score and plot
    /// together instead of running the falling bodies: a resolution study whose runs were made
    /// one per process or machine. Empty: run them.
    pub falling_from: Vec<std::path::PathBuf>,
}

impl Default for RigidConfig {
    fn default() -> Self {
        RigidConfig {
            dry: DryConfig::default(),
            fluid: false,
            only: String::new(),
            floating_resolution: 20,
            floating_time: 3.0,
            falling_resolutions: vec![20, 25, 50],
            falling_time: 1.0,
            falling_from: Vec::new(),
        }
    }
}

/// The results of `ryushi validate rigid`, as its `--json` prints them.
#[derive(Debug, Clone, Serialize)]
pub struct RigidBenchReport {
    /// Always `"rigid"`.
    pub benchmark: &'static str,
    /// One entry per sub-benchmark.
    pub results: Vec<RigidResult>,
    /// The falling bodies' trajectories.
    pub trajectories: Vec<super::rigid_fluid::Trajectory>,
    /// Wall-clock time of the whole run (s).
    pub wall_s: f64,
}

/// The largest distance between a trajectory and the finest one at the same times (linear
/// interpolation of the finest), over the finest one's largest displacement from its start.
pub fn trajectory_spread(
    coarse: &super::rigid_fluid::Trajectory,
    fine: &super::rigid_fluid::Trajectory,
) -> f64 {
    let f = &fine.samples;
    let (x0, y0) = (f[0].1, f[0].2);
    let travel = f
        .iter()
        .map(|s| ((s.1 - x0).powi(2) + (s.2 - y0).powi(2)).sqrt())
        .fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    let mut k = 0;
    for s in &coarse.samples {
        while k + 1 < f.len() && f[k + 1].0 < s.0 {
            k += 1;
        }
        if k + 1 >= f.len() {
            break;
        }
        let (a, b) = (f[k], f[k + 1]);
        let w = ((s.0 - a.0) / (b.0 - a.0)).clamp(0.0, 1.0);
        let (x, y) = (a.1 + w * (b.1 - a.1), a.2 + w * (b.2 - a.2));
        worst = worst.max(((s.1 - x).powi(2) + (s.2 - y).powi(2)).sqrt());
    }
    if travel > 0.0 { worst / travel } else { 0.0 }
}

/// Runs the rigid-body benchmarks, writing the falling bodies' trajectories to `out` (the CSV after
/// each resolution, the plot after the last).
pub fn run_rigid(
    cfg: &RigidConfig,
    out: &std::path::Path,
    log: &mut dyn FnMut(&str),
) -> Result<RigidBenchReport> {
    use super::rigid_fluid::{falling_body, floating_box};
    let start = std::time::Instant::now();
    let wanted = |name: &str| cfg.only.is_empty() || name.starts_with(cfg.only.as_str());
    let mut results: Vec<RigidResult> = if ["restitution", "two_point", "slope", "stack"]
        .iter()
        .any(|n| wanted(n))
    {
        run_dry(&cfg.dry, log)?
            .into_iter()
            .filter(|r| wanted(&r.name))
            .collect()
    } else {
        Vec::new()
    };
    let mut trajectories = Vec::new();
    let known = ["falling_cylinder", "falling_square", "falling_l_shape"];
    for path in &cfg.falling_from {
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        if !known.contains(&stem) {
            return Err(Error::invalid(
                format!("--falling-from {}", path.display()),
                "a trajectory file named falling_cylinder.csv, falling_square.csv or \
                 falling_l_shape.csv",
            ));
        }
    }
    if cfg.fluid && wanted("floating") {
        results.push(floating_box(
            cfg.floating_resolution,
            cfg.floating_time,
            log,
        )?);
    }
    if cfg.fluid {
        for name in ["cylinder", "square", "l_shape"] {
            let full = format!("falling_{name}");
            if !wanted(&full) {
                continue;
            }
            let mut runs = Vec::new();
            if cfg.falling_from.is_empty() {
                for &res in &cfg.falling_resolutions {
                    runs.push(falling_body(name, res, cfg.falling_time, Some(out), log)?);
                    // After each resolution, so that a long study stopped early keeps what it ran.
                    write_trajectories(&runs, out, &full)?;
                }
            } else {
                runs = loaded_trajectories(&cfg.falling_from, name)?;
                if runs.is_empty() {
                    continue;
                }
                log(&format!(
                    "{full}: read D/Δx = {} from --falling-from",
                    runs.iter()
                        .map(|r| r.resolution.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
                write_trajectories(&runs, out, &full)?;
            }
            let fine = runs.last().expect("at least one resolution");
            let spread = runs[..runs.len() - 1]
                .iter()
                .map(|r| trajectory_spread(r, fine))
                .fold(0.0, f64::max);
            let end = fine.samples.last().expect("samples");
            let mut res = RigidResult::new(&full, end.2, f64::NAN);
            res.spread = Some(spread);
            for r in &runs {
                let e = r.samples.last().expect("samples");
                res.details
                    .push((format!("D/dx={} final y (m)", r.resolution), e.2));
                res.details
                    .push((format!("D/dx={} final x (m)", r.resolution), e.1));
                res.details
                    .push((format!("D/dx={} final angle (rad)", r.resolution), e.3));
                if r.resolution != fine.resolution {
                    res.details.push((
                        format!("D/dx={} spread vs D/dx={}", r.resolution, fine.resolution),
                        trajectory_spread(r, fine),
                    ));
                }
                // Not known for a trajectory read from a file (no wall time there).
                if r.wall_s.is_finite() {
                    res.details
                        .push((format!("D/dx={} wall time (s)", r.resolution), r.wall_s));
                    res.details.push((
                        format!("D/dx={} fluid particles removed", r.resolution),
                        r.removed as f64,
                    ));
                }
                if r.stopped.is_some() {
                    let end = r.samples.last().map_or(0.0, |s| s.0);
                    res.details
                        .push((format!("D/dx={} STOPPED at t (s)", r.resolution), end));
                }
            }
            plot_trajectories(&runs, out, &full)?;
            trajectories.extend(runs);
            results.push(res);
        }
    }
    Ok(RigidBenchReport {
        benchmark: "rigid",
        results,
        trajectories,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// Writes `NAME.csv` with columns resolution, t, x, y, angle.
fn write_trajectories(
    runs: &[super::rigid_fluid::Trajectory],
    out: &std::path::Path,
    name: &str,
) -> Result<()> {
    let mut text = String::from("resolution,t,x,y,angle\n");
    for r in runs {
        for s in &r.samples {
            text.push_str(&format!(
                "{},{:.6e},{:.9e},{:.9e},{:.9e}\n",
                r.resolution, s.0, s.1, s.2, s.3
            ));
        }
    }
    let path = out.join(format!("{name}.csv"));
    std::fs::write(&path, text).map_err(|source| Error::Io { path, source })
}

/// The trajectories of falling body `name` (cylinder, square, l_shape) in those of `files`
/// named `falling_NAME.csv` (columns resolution, t, x, y, angle, as [`write_trajectories`]
/// writes them), one per resolution, coarsest first. Particle and step counts and wall times
/// are not in the file (0 and NaN); a resolution found twice is an error.
fn loaded_trajectories(
    files: &[std::path::PathBuf],
    name: &str,
) -> Result<Vec<super::rigid_fluid::Trajectory>> {
    use super::reference::Table;
    let stem = format!("falling_{name}");
    let mut by_resolution: std::collections::BTreeMap<usize, (String, Vec<Sample>)> =
        std::collections::BTreeMap::new();
    for path in files {
        if path.file_stem().and_then(|s| s.to_str()) != Some(stem.as_str()) {
            continue;
        }
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.clone(),
            source,
        })?;
        let table = Table::parse(&text, &origin)?;
        let columns = ["resolution", "t", "x", "y", "angle"];
        let cols: Vec<Vec<f64>> = columns
            .iter()
            .map(|c| {
                table.column(c).ok_or_else(|| {
                    Error::invalid(
                        format!("{origin}: column `{c}`"),
                        "the columns resolution, t, x, y, angle",
                    )
                })
            })
            .collect::<Result<_>>()?;
        let mut here: std::collections::BTreeMap<usize, Vec<Sample>> = Default::default();
        let [res, t, x, y, angle] = &cols[..] else {
            unreachable!("five columns asked for")
        };
        for (k, &r) in res.iter().enumerate() {
            if !(r >= 1.0 && r.fract() == 0.0) {
                return Err(Error::invalid(
                    format!("{origin}: data row {}: resolution {r}", k + 1),
                    "a whole number of particles across the body",
                ));
            }
            here.entry(r as usize)
                .or_default()
                .push((t[k], x[k], y[k], angle[k]));
        }
        for (res, samples) in here {
            if let Some((first, _)) = by_resolution.get(&res) {
                return Err(Error::invalid(
                    format!("{origin}: D/Δx = {res}, also in {first}"),
                    "each resolution in one file only",
                ));
            }
            by_resolution.insert(res, (origin.clone(), samples));
        }
    }
    Ok(by_resolution
        .into_iter()
        .map(|(resolution, (_, samples))| {
            super::rigid_fluid::Trajectory::recorded(name, resolution, samples)
        })
        .collect())
}

/// One trajectory sample (t, x, y, θ).
type Sample = (f64, f64, f64, f64);

/// Writes `NAME.png`: horizontal and vertical displacement of the centre of mass from its
/// release point and the rotation angle against time, one line per resolution.
fn plot_trajectories(
    runs: &[super::rigid_fluid::Trajectory],
    out: &std::path::Path,
    name: &str,
) -> Result<()> {
    use crate::io::plot::{LinearPanel, Marker, Series, draw_linear};
    let colours = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40)];
    let panel = |title: &str, y_label: &str, pick: &dyn Fn(&Sample) -> f64| LinearPanel {
        title: format!("{name}: {title}"),
        x_label: "t (s)".into(),
        y_label: y_label.into(),
        series: runs
            .iter()
            .enumerate()
            .map(|(k, r)| Series {
                label: format!("D/Δx = {}", r.resolution),
                points: r.samples.iter().map(|s| (s.0, pick(s))).collect(),
                color: colours[k % colours.len()],
                marker: Marker::Circle,
                dashed: false,
            })
            .collect(),
    };
    let (x0, y0) = runs
        .first()
        .and_then(|r| r.samples.first())
        .map_or((0.0, 0.0), |s| (s.1, s.2));
    let path = out.join(format!("{name}.png"));
    draw_linear(
        &path,
        &[
            panel("horizontal displacement", "x − x₀ (m)", &|s| s.1 - x0),
            panel("vertical displacement", "y − y₀ (m)", &|s| s.2 - y0),
            panel("rotation", "θ (rad)", &|s| s.3),
        ],
        1500,
        500,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate::rigid_fluid::Trajectory;

    fn fall(resolution: usize, lag: f64) -> Trajectory {
        // A body falling 0.1 m at 0.1 m/s, `lag` metres behind.
        let samples = (0..=100)
            .map(|k| {
                let t = 0.01 * k as f64;
                (t, 0.15, 0.2 - 0.1 * t + if k > 0 { lag } else { 0.0 }, 0.0)
            })
            .collect();
        Trajectory::recorded("square", resolution, samples)
    }

    #[test]
    fn trajectories_read_back_from_separate_files_give_the_spread_of_their_offset() {
        let dir = std::env::temp_dir().join(format!("ryushi_falling_from_{}", std::process::id()));
        let (a, b) = (dir.join("a"), dir.join("b"));
        std::fs::create_dir_all(&a).unwrap();
        std::fs::create_dir_all(&b).unwrap();
        // Written in separate runs: the finest alone, the two coarser together.
        write_trajectories(&[fall(50, 0.0)], &a, "falling_square").unwrap();
        write_trajectories(&[fall(20, 0.002), fall(25, 0.001)], &b, "falling_square").unwrap();
        let files = vec![a.join("falling_square.csv"), b.join("falling_square.csv")];
        let runs = loaded_trajectories(&files, "square").unwrap();
        assert_eq!(
            runs.iter().map(|r| r.resolution).collect::<Vec<_>>(),
            [20, 25, 50]
        );
        assert_eq!(runs[2].samples.len(), 101);
        // Offsets of 2 and 1 mm over a fall of 0.1 m: 2 % and 1 %.
        assert!((trajectory_spread(&runs[0], &runs[2]) - 0.02).abs() < 1e-9);
        assert!((trajectory_spread(&runs[1], &runs[2]) - 0.01).abs() < 1e-9);
        // No file for this shape: nothing read.
        assert!(loaded_trajectories(&files, "cylinder").unwrap().is_empty());
        // The same resolution in two files is refused, naming both.
        write_trajectories(&[fall(50, 0.0)], &b, "falling_square").unwrap();
        let err = loaded_trajectories(&files, "square")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("D/Δx = 50") && err.contains("also in"),
            "{err}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
