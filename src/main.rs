//! The `ryushi` command line: parses arguments, calls the library, prints the outcome.
//! Exit codes: 0 success, 1 a run that failed, 2 bad input or arguments.

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use ryushi::kernel::KernelKind;
use ryushi::operators::Conditioning;
use ryushi::validate::operators::{Study, StudyConfig, plot_study, run_study, table};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "ryushi",
    version,
    about = "ryushi (粒子): particle methods for the multiphysics of natural disasters"
)]
struct Cli {
    /// Worker threads (default: all cores).
    #[arg(long, global = true, value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a built-in verification or validation benchmark and compare with the reference.
    #[command(subcommand)]
    Validate(Validate),
    /// Time the lid-driven cavity (a number of steps, or from t = 0 to a time with the errors
    /// against Ghia et al.): particle-steps/s and the share of each phase (neighbours, operator
    /// weights, PPE assembly, PPE solve, rest).
    Bench(BenchArgs),
    /// Run a case file: progress, ParaView frames (.pvd + .vtp), series.csv, checkpoints.
    Run(RunArgs),
    /// Validate a case file without running it: particle counts, Δt, steps, memory, problems.
    Check(CheckArgs),
    /// Write a commented example case: cavity, dam-break-2d, sloshing-tank, couette, landslide.
    New(NewArgs),
    /// Draw PNG frames of a run's output (particles coloured by a field).
    Render(RenderArgs),
}

#[derive(Args)]
struct RunArgs {
    /// The case file (TOML; see docs/case-format.md).
    case: PathBuf,
    /// Output folder (default: the case's simulation.output_dir).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continue from a checkpoint.bin of this case.
    #[arg(long)]
    restart: Option<PathBuf>,
    /// Print no progress (only the summary).
    #[arg(long)]
    quiet: bool,
}

#[derive(Args)]
struct CheckArgs {
    /// The case file.
    case: PathBuf,
}

#[derive(Args)]
struct NewArgs {
    /// Template: cavity, dam-break-2d, sloshing-tank, couette or landslide.
    template: String,
    /// Folder to write it into.
    #[arg(default_value = ".")]
    dir: PathBuf,
}

#[derive(Args)]
struct RenderArgs {
    /// A run's output folder (with its .pvd).
    dir: PathBuf,
    /// Colour the fluid by: velocity, pressure, density or material (which fluid).
    #[arg(long, default_value = "velocity")]
    field: String,
    /// Folder for the PNG frames (default: DIR/frames).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct BenchArgs {
    /// Reynolds number of the cavity.
    #[arg(long, default_value_t = 100)]
    re: u32,
    /// Fluid particles per side.
    #[arg(long, default_value_t = 50)]
    nx: usize,
    /// Steps to time (after one untimed warm-up step); ignored with --time.
    #[arg(long, default_value_t = 200)]
    steps: usize,
    /// Run from t = 0 to this simulated time instead (every step timed), then report the
    /// centreline errors against Ghia et al. (1982) as well.
    #[arg(long)]
    time: Option<f64>,
    /// Laplacian: standard, 2nd, 2nd_decoupled, cubic.
    #[arg(long, default_value = "2nd")]
    laplacian: String,
    /// CFL number (default: the cavity validation's).
    #[arg(long)]
    cfl: Option<f64>,
    /// Viscous number C_ν of Δt ≤ C_ν h²/ν (default: the cavity validation's).
    #[arg(long)]
    viscous_number: Option<f64>,
    /// Relative residual of the PPE solve (default: the cavity validation's).
    #[arg(long)]
    tolerance: Option<f64>,
    /// Print the result as one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Subcommand)]
enum Validate {
    /// Accuracy and convergence order of the SPH gradient and Laplacian models on Franke's
    /// function (2D) and sin 2x·cos 3y·eᶻ (3D), ordered and disordered particles.
    Operators(OperatorArgs),
    /// Lid-driven cavity against Ghia, Ghia & Shin (1982): centreline velocity errors.
    Cavity(CavityArgs),
    /// 2D dam break against Martin & Moyce (1952) and Koshizuka & Oka (1996): surge-front
    /// position until the front reaches the far wall.
    Dambreak(DambreakArgs),
    /// Rigid bodies with energy-tracking impulse contacts against analytic answers:
    /// restitution, two-point contact, block on a slope, stack of boxes, floating box,
    /// bodies falling into water.
    Rigid(RigidArgs),
    /// Total-Lagrangian SPH solids against closed forms: plate period, uniaxial/biaxial
    /// compression and tension of a Mohr–Coulomb block, Brazilian test.
    Solid(SolidArgs),
    /// Flow past a circular cylinder through an open channel (inflow and outflow buffers):
    /// mean drag, lift amplitude and Strouhal number against Williamson (1988) and the
    /// published drag bands; recirculation length of a steady wake.
    Cylinder(CylinderArgs),
    /// Non-Newtonian fluids against closed forms and published laws: steady channel flow of a
    /// Bingham and of a Herschel–Bulkley fluid (velocity profile and plug width), collapse of
    /// granular columns (μ(I) run-out against Lajeunesse et al. 2005 and Lube et al. 2005).
    Rheology(RheologyArgs),
    /// Taylor–Green vortex (Taylor & Green 1937) in a periodic square: the decay rate of the
    /// kinetic energy, the velocity and the pressure against the exact solution — the
    /// scheme's numerical dissipation — and its convergence with resolution.
    TaylorGreen(TaylorGreenArgs),
}

#[derive(Args)]
struct TaylorGreenArgs {
    /// Reynolds number U L/ν (L the period, U the initial peak speed).
    #[arg(long, default_value_t = 100.0)]
    re: f64,
    /// Particles along the period L.
    #[arg(long, default_value_t = 40)]
    resolution: usize,
    /// Run each of --resolutions and report the observed orders.
    #[arg(long)]
    convergence: bool,
    /// The resolutions of --convergence, coarsest to finest.
    #[arg(long, value_delimiter = ',', default_value = "20,40,80")]
    resolutions: Vec<usize>,
    /// Simulated time in L/U.
    #[arg(long, default_value_t = 1.0)]
    end_time: f64,
    /// Courant number of the time step (default: the solver's, 0.2).
    #[arg(long)]
    cfl: Option<f64>,
    /// Density-invariance relaxation α of the pressure Poisson equation (default: the
    /// solver's, 0.01).
    #[arg(long)]
    alpha: Option<f64>,
    /// Switch particle shifting off.
    #[arg(long)]
    no_shifting: bool,
    /// Anti-clumping coefficient R of the shift (Lind et al. 2012, Eq. 11).
    #[arg(long, default_value_t = 0.2)]
    anti_clumping: f64,
    /// Print the result as one JSON object on stdout (progress goes to stderr).
    #[arg(long)]
    json: bool,
    /// Folder for the plots.
    #[arg(long, default_value = "out/taylor_green")]
    out: PathBuf,
    /// Do not draw the PNG plots.
    #[arg(long)]
    no_plot: bool,
}

#[derive(Args)]
struct RheologyArgs {
    /// Cases to run (comma-separated): bingham_poiseuille, herschel_bulkley_poiseuille,
    /// granular_collapse, vertical_cut, viscous_coiling, or all.
    #[arg(long, value_delimiter = ',', default_value = "all")]
    case: Vec<String>,
    /// Fluid particles across the channel.
    #[arg(long, default_value_t = 40)]
    resolution: usize,
    /// Particles across the granular column's width (at 10 the deposit's thin front is two
    /// particles thick and its run-out scatters by a column's width between time steps).
    #[arg(long, default_value_t = 20)]
    collapse_resolution: usize,
    /// Aspect ratios H₀/L₀ of the granular columns.
    #[arg(long, value_delimiter = ',', default_value = "0.5,1,2,4,8")]
    aspects: Vec<f64>,
    /// Particles across the vertical cut's height.
    #[arg(long, default_value_t = 20)]
    cut_resolution: usize,
    /// The lowest and highest cut heights of the sweep, in c/γ (the critical height is then
    /// bisected between them).
    #[arg(long, value_delimiter = ',', num_args = 2, default_values_t = [3.0, 5.0])]
    cut_heights: Vec<f64>,
    /// Bisections of the cut's critical height.
    #[arg(long, default_value_t = 4)]
    cut_bisections: usize,
    /// Particles across the coiling jet's nozzle.
    #[arg(long, default_value_t = 6)]
    coiling_resolution: usize,
    /// Simulated time of the coiling jet (s).
    #[arg(long, default_value_t = 0.6)]
    coiling_end_time: f64,
    /// Print the results as one JSON object on stdout (progress goes to stderr).
    #[arg(long)]
    json: bool,
    /// Folder for the plots and profiles.
    #[arg(long, default_value = "out/rheology")]
    out: PathBuf,
    /// Do not draw the PNG plots.
    #[arg(long)]
    no_plot: bool,
}

#[derive(Args)]
struct CylinderArgs {
    /// Reynolds number U D/ν.
    #[arg(long, default_value_t = 100.0)]
    re: f64,
    /// Particles across the cylinder diameter, D/Δx.
    #[arg(long, default_value_t = 10)]
    resolution: usize,
    /// Run each of --resolutions and report the drag's convergence.
    #[arg(long)]
    convergence: bool,
    /// The resolutions D/Δx of --convergence, coarsest to finest.
    #[arg(long, value_delimiter = ',', default_value = "10,12,14")]
    resolutions: Vec<usize>,
    /// Simulated time in D/U (default 80).
    #[arg(long)]
    end_time: Option<f64>,
    /// Start of the statistics window in D/U (default 40, or 60 for a steady wake, Re < 47).
    #[arg(long)]
    average_from: Option<f64>,
    /// A confined DFG benchmark of Schäfer & Turek (1996) instead: a channel 22 D × 4.1 D with
    /// no-slip walls and a parabolic inflow, the cylinder 2 D from the inlet and the lower
    /// wall. `2d-1` (the default when no value is given): Re = 20, steady; compares C_D, C_L,
    /// the recirculation length and the stagnation pressure difference with their bands.
    /// `2d-2`: Re = 100, periodic; compares the largest C_D and C_L over a period and the
    /// Strouhal number with their bands. --re, --length and --width are ignored.
    #[arg(long, num_args = 0..=1, default_missing_value = "2d-1", value_parser = ["2d-1", "2d-2"])]
    schafer_turek: Option<String>,
    /// Channel length in D (inlet to outlet).
    #[arg(long, default_value_t = 25.0)]
    length: f64,
    /// Channel width in D (periodic across the stream).
    #[arg(long, default_value_t = 20.0)]
    width: f64,
    /// No-slip on the cylinder in the viscous term: pairwise (linear extrapolation through the
    /// wall per pair, Morris et al. 1997) or adami (wall velocity 2U_w − ũ, Adami et al. 2012).
    #[arg(long, default_value = "pairwise")]
    wall_velocity: String,
    /// Build the cylinder and the fluid around it from concentric rings of particles (the
    /// wall surface exactly the circle r = D/2 at every resolution) instead of cutting the
    /// circle out of the lattice.
    #[arg(long)]
    body_fitted: bool,
    /// Courant number of the time step (default: the solver's, 0.2).
    #[arg(long)]
    cfl: Option<f64>,
    /// Density-invariance relaxation α of the pressure Poisson equation (default: the
    /// solver's, 0.01).
    #[arg(long)]
    alpha: Option<f64>,
    /// Coefficient C of the particle shift δr = −C h² ∇C per step (default: the solver's,
    /// 0.2; 0 switches shifting off).
    #[arg(long)]
    shifting: Option<f64>,
    /// How the shift's diffusion coefficient scales: per-step (D = C h², Lind et al. 2012) or
    /// velocity (D = C h |u| Δt, Skillen et al. 2013; DualSPHysics's C = 2).
    #[arg(long, value_parser = ["per-step", "velocity"])]
    shifting_form: Option<String>,
    /// Print the result as one JSON object on stdout (progress goes to stderr).
    #[arg(long)]
    json: bool,
    /// Folder for the plots and force histories.
    #[arg(long, default_value = "out/cylinder")]
    out: PathBuf,
    /// Do not draw the PNG plots.
    #[arg(long)]
    no_plot: bool,
}

#[derive(Args)]
struct SolidArgs {
    /// Print the results as one JSON object on stdout (progress goes to stderr).
    #[arg(long)]
    json: bool,
    /// Folder for the plots and results.json.
    #[arg(long, default_value = "out/solid")]
    out: PathBuf,
    /// Particles across the plate thickness.
    #[arg(long, default_value_t = 10)]
    plate_layers: usize,
    /// Particles across the block width (the height is twice that).
    #[arg(long, default_value_t = 40)]
    block_particles: usize,
    /// Particles across the Brazilian disc diameter.
    #[arg(long, default_value_t = 60)]
    disc_particles: usize,
    /// Particles across the width of the 3D J2 tension block.
    #[arg(long, default_value_t = 12)]
    j2_particles: usize,
    /// Do not draw the PNG plots.
    #[arg(long)]
    no_plot: bool,
}

#[derive(Args)]
struct RigidArgs {
    /// Print the results as one JSON object on stdout (progress goes to stderr).
    #[arg(long)]
    json: bool,
    /// Folder for the plots and results.json.
    #[arg(long, default_value = "out/rigid")]
    out: PathBuf,
    /// Particles across the disc diameter of the dry benchmarks.
    #[arg(long, default_value_t = 20)]
    resolution: usize,
    /// Also run the fluid benchmarks: the floating box (about 4 minutes on 2 cores) and the
    /// falling cylinder, square and L-shape at each of --falling-resolutions (D/Δx = 50 takes
    /// 40–50 minutes per shape on 2 cores; see the README).
    #[arg(long)]
    fluid: bool,
    /// Only the benchmarks whose name starts with this (e.g. floating, falling_square).
    #[arg(long, default_value = "")]
    only: String,
    /// Falling-body resolutions D/Δx, coarsest to finest.
    #[arg(long, value_delimiter = ',', default_value = "20,25,50")]
    falling_resolutions: Vec<usize>,
    /// Simulated time of the falling bodies (s).
    #[arg(long, default_value_t = 1.0)]
    falling_time: f64,
    /// Simulated time of the floating box (s).
    #[arg(long, default_value_t = 3.0)]
    floating_time: f64,
    /// Instead of running the falling bodies, score and plot the trajectories in these
    /// falling_NAME.csv files from earlier runs (e.g. one resolution per process), comma-separated.
    #[arg(long, value_delimiter = ',')]
    falling_from: Vec<PathBuf>,
}

#[derive(Args)]
struct DambreakArgs {
    /// Fluid particles across the column width a (the column is 2a high).
    #[arg(long, default_value_t = 40)]
    nx: usize,
    /// Free-surface detection: kernel_sum or position_divergence.
    #[arg(long, default_value = "kernel_sum")]
    detection: String,
    /// Threshold of the detection (default 0.95 for kernel_sum, 1.5 for position_divergence).
    #[arg(long)]
    threshold: Option<f64>,
    /// Surface scan of Marrone et al. (2010) on top of the detection: also a surface particle
    /// where the region just beyond it along its outward normal is empty (on/off).
    #[arg(long, default_value = "off")]
    scan: String,
    /// Simulated time (s): through the impact on the far wall and the overturning wave.
    #[arg(long, default_value_t = 1.5)]
    end_time: f64,
    /// Stop when the front reaches the far wall (front position only, no impact).
    #[arg(long)]
    front_only: bool,
    /// CFL number C of Δt ≤ C h/|u|max.
    #[arg(long, default_value_t = 0.2)]
    cfl: f64,
    /// Density-invariance relaxation α of the PPE.
    #[arg(long, default_value_t = 0.01)]
    alpha: f64,
    /// Laplacian for the PPE and viscous term: standard, 2nd, 2nd_decoupled, cubic.
    #[arg(long, default_value = "2nd")]
    laplacian: String,
    /// The linear pressure field the surface band's standard rows are completed with:
    /// hydrostatic (ρ₀ g) or last_gradient (each particle's ∇p of the last step).
    #[arg(long, default_value = "hydrostatic")]
    band_completion: String,
    /// Fluid–fluid collision distance, as a fraction of the particle spacing (0: no collisions;
    /// pairs closer than it that approach each other collide inelastically).
    #[arg(long, default_value_t = 0.8)]
    collision: f64,
    /// Coefficient of restitution of the fluid–fluid collisions, in [0, 1].
    #[arg(long, default_value_t = 0.2)]
    restitution: f64,
    /// Print the result as one JSON object on stdout (progress goes to stderr).
    #[arg(long)]
    json: bool,
    /// Folder for the plots.
    #[arg(long, default_value = "out/dambreak")]
    out: PathBuf,
    /// Do not draw the PNG plots.
    #[arg(long)]
    no_plot: bool,
}

#[derive(Args)]
struct CavityArgs {
    /// Reynolds number U L / ν: 100, 400, 1000, 3200, 5000, 7500 or 10000.
    #[arg(long, default_value_t = 100)]
    re: u32,
    /// Fluid particles per side.
    #[arg(long, default_value_t = 50)]
    nx: usize,
    /// Laplacian for the PPE and viscous term: standard, 2nd, 2nd_decoupled, cubic.
    #[arg(long, default_value = "2nd")]
    laplacian: String,
    /// Gradient for ∇p and ∇·u*: standard, corrected, 2nd.
    #[arg(long, default_value = "corrected")]
    gradient: String,
    /// Stop at this simulated time even if not steady (default: 15 at Re 100, 40 above).
    #[arg(long)]
    max_time: Option<f64>,
    /// Density-invariance relaxation α of the PPE.
    #[arg(long, default_value_t = 0.01)]
    alpha: f64,
    /// CFL number C of Δt ≤ C h/|u|max.
    #[arg(long, default_value_t = 0.3)]
    cfl: f64,
    /// Viscous number C_ν of Δt ≤ C_ν h²/ν.
    #[arg(long, default_value_t = 0.25)]
    viscous_number: f64,
    /// Relative-residual tolerance of the PPE solve.
    #[arg(long, default_value_t = 1e-6)]
    tolerance: f64,
    /// Preconditioner of the PPE solve: jacobi or amg.
    #[arg(long, default_value = "amg")]
    preconditioner: String,
    /// No-slip in the viscous term: adami (wall velocity 2U_w − ũ, Adami et al. 2012) or
    /// pairwise (linear extrapolation through the wall per pair, Morris et al. 1997).
    #[arg(long, default_value = "adami")]
    wall_velocity: String,
    /// Turn particle shifting off.
    #[arg(long)]
    no_shifting: bool,
    /// Print the result as one JSON object on stdout.
    #[arg(long)]
    json: bool,
    /// Folder for plots and results.
    #[arg(long, default_value = "out/cavity")]
    out: PathBuf,
    /// Do not draw the PNG plots.
    #[arg(long)]
    no_plot: bool,
}

#[derive(Args)]
struct OperatorArgs {
    /// Print the results as one JSON object on stdout (progress goes to stderr).
    #[arg(long)]
    json: bool,
    /// Folder for the plots and results.json.
    #[arg(long, default_value = "out/operators")]
    out: PathBuf,
    /// Smoothing kernel: cubic_spline, quintic_spline, wendland_c2, wendland_c4.
    #[arg(long, default_value = "wendland_c2")]
    kernel: String,
    /// h/Δx in 2D.
    #[arg(long, default_value_t = 1.5, allow_negative_numbers = true)]
    hdx_2d: f64,
    /// h/Δx in 3D.
    #[arg(long, default_value_t = 1.3, allow_negative_numbers = true)]
    hdx_3d: f64,
    /// Particles per unit length in 2D, comma separated, coarsest first.
    #[arg(long, value_delimiter = ',', default_values_t = [20usize, 40, 80, 160, 320])]
    n_2d: Vec<usize>,
    /// Particles per unit length in 3D, comma separated, coarsest first.
    #[arg(long, value_delimiter = ',', default_values_t = [10usize, 20, 40])]
    n_3d: Vec<usize>,
    /// Seed of the particle disorder.
    #[arg(long, default_value_t = 2023)]
    seed: u64,
    /// Fallback limit: smallest singular value of the moment matrix L_i⁻¹.
    #[arg(long, default_value_t = Conditioning::default().min_moment_singular_value)]
    min_moment: f64,
    /// Fallback limit: largest condition number of the 2nd-order system.
    #[arg(long, default_value_t = Conditioning::default().max_second_order_condition)]
    max_cond_2nd: f64,
    /// Fallback limit: largest condition number of the cubic least-squares matrix.
    #[arg(long, default_value_t = Conditioning::default().max_cubic_condition)]
    max_cond_cubic: f64,
    /// Do not draw the PNG plots.
    #[arg(long)]
    no_plot: bool,
}

/// A failure with the exit code it maps to.
struct Failure {
    code: u8,
    error: anyhow::Error,
}

impl From<anyhow::Error> for Failure {
    fn from(error: anyhow::Error) -> Self {
        let code = match error.downcast_ref::<ryushi::Error>() {
            Some(
                ryushi::Error::InvalidInput { .. }
                | ryushi::Error::Io { .. }
                | ryushi::Error::Case { .. },
            ) => 2,
            _ => 1,
        };
        Failure { code, error }
    }
}

/// Output piped into `head` or the like ends quietly when the reader closes the pipe, as the
/// Unix default has it: the Rust runtime ignores SIGPIPE, so a `println!` on the closed pipe
/// would panic with a backtrace instead.
#[cfg(unix)]
fn default_sigpipe() {
    // SAFETY: `signal` with SIG_DFL only resets the disposition; no handler runs, and it is
    // called at the start of `main`, before any other thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    #[cfg(unix)]
    default_sigpipe();
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {}", error_chain(&f.error));
            ExitCode::from(f.code)
        }
    }
}

/// The error and its causes joined by ": ", as anyhow's `{:#}` does, leaving out a cause whose
/// message already ends the text (`ryushi::Error::Io` shows its io::Error in its own message,
/// and the chain would repeat it).
fn error_chain(error: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in error.chain() {
        let message = cause.to_string();
        if text.ends_with(&message) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&message);
    }
    text
}

fn run(cli: Cli) -> Result<(), Failure> {
    if let Some(n) = cli.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n as usize)
            .build_global()
            .context("starting the thread pool")?;
    }
    // The command runs on a worker of the pool, so its parallel loops start without handing
    // each one from the main thread to the pool and back (a wake-up and a sleep per loop).
    rayon::scope(|_| dispatch(cli.command))
}

fn dispatch(command: Command) -> Result<(), Failure> {
    match command {
        Command::Validate(Validate::Operators(args)) => validate_operators(args),
        Command::Validate(Validate::Cavity(args)) => validate_cavity(args),
        Command::Validate(Validate::Solid(args)) => validate_solid(args),
        Command::Validate(Validate::Dambreak(args)) => validate_dambreak(args),
        Command::Validate(Validate::Rigid(args)) => validate_rigid(args),
        Command::Validate(Validate::Cylinder(args)) => validate_cylinder(args),
        Command::Validate(Validate::Rheology(args)) => validate_rheology(args),
        Command::Validate(Validate::TaylorGreen(args)) => validate_taylor_green(args),
        Command::Bench(args) => bench(args),
        Command::Run(args) => run_case(args),
        Command::Check(args) => check_case(args),
        Command::New(args) => new_case(args),
        Command::Render(args) => render(args),
    }
}

fn run_case(args: RunArgs) -> Result<(), Failure> {
    use ryushi::run::{ProgressMode, RunOptions};
    let opts = RunOptions {
        out: args.out,
        restart: args.restart,
        progress: if args.quiet {
            ProgressMode::Quiet
        } else {
            ProgressMode::Auto
        },
    };
    let s = ryushi::run::run_case(&args.case, &opts)
        .with_context(|| format!("ryushi run {}", args.case.display()))?;
    println!(
        "done: {} steps to t = {:.6} s, {} particles, {} frames, {:.1} s wall ({:.3e} particle-steps/s, {:.1} PPE iterations per step); output in {}",
        s.steps,
        s.time,
        s.particles,
        s.frames,
        s.wall_s,
        s.particles as f64 * s.steps_taken as f64 / s.wall_s.max(1e-9),
        s.mean_ppe_iterations,
        s.out.display()
    );
    let ph = &s.phases;
    if ph.total() > 0.0 {
        println!(
            "fluid steps by phase: {}; outside the fluid step (output, checkpoints, bodies) {:.1} %",
            phase_shares(ph, s.wall_s),
            (100.0 - 100.0 * ph.total() / s.wall_s.max(1e-9)).max(0.0)
        );
    }
    Ok(())
}

fn check_case(args: CheckArgs) -> Result<(), Failure> {
    // The errors name the case file and key themselves.
    let report = ryushi::run::check_case(&args.case).map_err(anyhow::Error::new)?;
    println!("{report}");
    Ok(())
}

fn new_case(args: NewArgs) -> Result<(), Failure> {
    let path =
        ryushi::case::templates::write_template(&args.template, &args.dir).context("ryushi new")?;
    println!("wrote {}", path.display());
    Ok(())
}

fn render(args: RenderArgs) -> Result<(), Failure> {
    use ryushi::io::render::{RenderField, render_run};
    let field = RenderField::from_name(&args.field).context("ryushi render")?;
    let out = args.out.unwrap_or_else(|| args.dir.join("frames"));
    let files = render_run(&args.dir, field, &out)
        .with_context(|| format!("ryushi render {}", args.dir.display()))?;
    println!("wrote {} frames to {}", files.len(), out.display());
    Ok(())
}

fn validate_operators(args: OperatorArgs) -> Result<(), Failure> {
    let kernel = KernelKind::from_name(&args.kernel).context("--kernel")?;
    let cfg = StudyConfig {
        kernel,
        h_over_dx_2d: args.hdx_2d,
        h_over_dx_3d: args.hdx_3d,
        n_2d: args.n_2d.clone(),
        n_3d: args.n_3d.clone(),
        seed: args.seed,
        conditioning: Conditioning {
            min_moment_singular_value: args.min_moment,
            max_second_order_condition: args.max_cond_2nd,
            max_cubic_condition: args.max_cond_cubic,
        },
        ..StudyConfig::default()
    };
    cfg.validate().context("validate operators")?;
    let mut log = |line: String| eprintln!("{line}");
    let study: Study = run_study(&cfg, &mut log).context("validate operators")?;
    create_out_dir(&args.out)?;
    let json = serde_json::to_string(&study).context("serialising the results")?;
    let results_path = args.out.join("results.json");
    std::fs::write(&results_path, &json)
        .map_err(|source| ryushi::Error::Io {
            path: results_path.clone(),
            source,
        })
        .context("writing results.json")?;
    if args.json {
        println!("{json}");
    } else {
        println!("{}", table(&study));
        println!("\nresults: {}", results_path.display());
        println!("wall time: {:.1} s", study.wall_s);
    }
    if !args.no_plot {
        let files = plot_study(&study, &args.out).context("drawing the convergence plots")?;
        for f in files {
            eprintln!("plot: {}", f.display());
        }
    }
    Ok(())
}

fn validate_solid(args: SolidArgs) -> Result<(), Failure> {
    use ryushi::validate::solid::{SolidBenchConfig, plot_solid, run_solid};
    let cfg = SolidBenchConfig {
        plate_layers: args.plate_layers,
        block_particles: args.block_particles,
        disc_particles: args.disc_particles,
        j2_particles: args.j2_particles,
        ..SolidBenchConfig::default()
    };
    let report = run_solid(&cfg, &mut |line| eprintln!("{line}")).context("validate solid")?;
    create_out_dir(&args.out)?;
    let json = write_results_json(&args.out, &report)?;
    if args.json {
        println!("{json}");
    } else {
        println!(
            "{:<32} {:>14} {:>14} {:>9}",
            "benchmark", "measured", "expected", "error"
        );
        for r in &report.results {
            let err = if r.expected != 0.0 {
                format!("{:+.2} %", 100.0 * (r.measured - r.expected) / r.expected)
            } else {
                format!("{:.3}", r.measured)
            };
            println!(
                "{:<32} {:>14.6e} {:>14.6e} {:>9}",
                r.name, r.measured, r.expected, err
            );
        }
    }
    if !args.no_plot {
        for f in plot_solid(&report, &args.out).context("plotting")? {
            eprintln!("plot: {}", f.display());
        }
    }
    Ok(())
}

/// The table of `validate cylinder --schafer-turek`: each run against the DFG 2D-1 bands.
fn print_schafer_turek(reports: &[ryushi::validate::cylinder::CylinderReport]) {
    use ryushi::validate::cylinder::SCHAFER_TUREK_2D1 as R;
    println!(
        "DFG benchmark 2D-1 (Schäfer & Turek 1996): Re = 20, channel 22 D × 4.1 D, no-slip walls, parabolic inflow"
    );
    println!(
        "{:>6} {:>10} {:>8} {:>10} {:>9} {:>8} {:>8} {:>8}",
        "D/Δx", "particles", "C_D", "C_D pairs", "C_L", "L_a/D", "Δp/ρU²", "wall s"
    );
    for r in reports {
        println!(
            "{:>6} {:>10} {:>8.4} {:>10.4} {:>9.5} {:>8.4} {:>8.4} {:>8.1}",
            r.resolution,
            r.particles,
            r.cd_mean,
            r.cd_pair,
            r.cl_mean,
            r.recirculation_length,
            r.pressure_drop,
            r.wall_s
        );
    }
    println!(
        "{:>6} {:>10} {:>8} {:>10} {:>9} {:>8} {:>8}",
        "ref.",
        "",
        format!("{:.2}–{:.2}", R.cd.0, R.cd.1),
        "",
        format!("{:.4}–{:.4}", R.cl.0, R.cl.1),
        format!(
            "{:.3}–{:.3}",
            R.recirculation_length.0, R.recirculation_length.1
        ),
        format!("{:.3}–{:.3}", R.pressure_drop.0, R.pressure_drop.1),
    );
    let fine = reports.last().expect("one run at least");
    let error = |x: f64, (a, b): (f64, f64)| 100.0 * (x / (0.5 * (a + b)) - 1.0);
    println!(
        "errors against the middle of each band: C_D {:+.2} % (pair forces {:+.2} %), L_a {:+.2} %, Δp {:+.2} %",
        error(fine.cd_mean, R.cd),
        error(fine.cd_pair, R.cd),
        error(fine.recirculation_length, R.recirculation_length),
        error(fine.pressure_drop, R.pressure_drop)
    );
}

/// The table of `validate cylinder --schafer-turek 2d-2`: each run against the DFG 2D-2 bands.
fn print_schafer_turek_2d2(reports: &[ryushi::validate::cylinder::CylinderReport]) {
    use ryushi::validate::cylinder::SCHAFER_TUREK_2D2 as R;
    println!(
        "DFG benchmark 2D-2 (Schäfer & Turek 1996): Re = 100, channel 22 D × 4.1 D, no-slip walls, parabolic inflow"
    );
    println!(
        "{:>6} {:>10} {:>9} {:>8} {:>10} {:>8} {:>8} {:>9} {:>15} {:>8}",
        "D/Δx",
        "particles",
        "C_D,max",
        "C_D",
        "C_D pairs",
        "C_L,max",
        "St",
        "periods",
        "C_D halves",
        "wall s"
    );
    for r in reports {
        println!(
            "{:>6} {:>10} {:>9.4} {:>8.4} {:>10.4} {:>8.4} {:>8.4} {:>9.1} {:>7.4}/{:<7.4} {:>8.1}",
            r.resolution,
            r.particles,
            r.cd_max,
            r.cd_mean,
            r.cd_pair,
            r.cl_max,
            r.strouhal,
            r.window_periods,
            r.cd_halves.0,
            r.cd_halves.1,
            r.wall_s
        );
    }
    println!(
        "{:>6} {:>10} {:>9} {:>8} {:>10} {:>8} {:>8}",
        "ref.",
        "",
        format!("{:.2}–{:.2}", R.cd_max.0, R.cd_max.1),
        "",
        "",
        format!("{:.2}–{:.2}", R.cl_max.0, R.cl_max.1),
        format!("{:.3}–{:.3}", R.strouhal.0, R.strouhal.1),
    );
    let fine = reports.last().expect("one run at least");
    let error = |x: f64, (a, b): (f64, f64)| 100.0 * (x / (0.5 * (a + b)) - 1.0);
    if fine.strouhal > 0.0 {
        println!(
            "errors against the middle of each band: C_D,max {:+.2} %, C_L,max {:+.2} %, St {:+.2} %",
            error(fine.cd_max, R.cd_max),
            error(fine.cl_max, R.cl_max),
            error(fine.strouhal, R.strouhal)
        );
    } else {
        println!(
            "no vortex shedding found in the statistics window (a later --end-time or an earlier --average-from)"
        );
    }
}

fn validate_taylor_green(args: TaylorGreenArgs) -> Result<(), Failure> {
    use ryushi::validate::taylor_green::{
        TaylorGreenConfig, observed_order, plot_taylor_green, run_taylor_green,
    };
    let resolutions = if args.convergence {
        args.resolutions.clone()
    } else {
        vec![args.resolution]
    };
    if resolutions.is_empty() {
        return Err(bad_input(
            "--resolutions (empty)",
            "one or more resolutions",
        ));
    }
    if !args.no_plot {
        create_out_dir(&args.out)?;
    }
    let mut reports = Vec::new();
    for &n in &resolutions {
        let mut cfg = TaylorGreenConfig::new(args.re, n);
        cfg.end_time = args.end_time;
        if let Some(c) = args.cfl {
            cfg.cfl = c;
        }
        if let Some(a) = args.alpha {
            cfg.alpha = a;
        }
        if !(args.anti_clumping.is_finite() && args.anti_clumping >= 0.0) {
            return Err(bad_input(
                format!("--anti-clumping {}", args.anti_clumping),
                "R ≥ 0",
            ));
        }
        if let Some(s) = cfg.shifting.as_mut() {
            s.anti_clumping = args.anti_clumping;
        }
        if args.no_shifting {
            cfg.shifting = None;
        }
        let mut next = 0.0;
        let report = run_taylor_green(&cfg, &mut |t, ratio| {
            if t >= next {
                next += 0.1;
                eprintln!(
                    "taylor-green Re {} n {n}: t = {t:.3}, E/E_exact = {ratio:.4}",
                    cfg.re
                );
            }
        })
        .with_context(|| format!("validate taylor-green at {n} particles along L"))?;
        reports.push(report);
    }
    if !args.no_plot {
        let path = plot_taylor_green(&reports, &args.out).context("plotting")?;
        eprintln!("wrote {}", path.display());
    }
    if args.json {
        let v = if args.convergence {
            serde_json::json!({"benchmark": "taylor_green_convergence", "re": args.re, "runs": reports})
        } else {
            serde_json::to_value(&reports[0]).context("serialising the result")?
        };
        println!("{v}");
        return Ok(());
    }
    let first = &reports[0];
    println!(
        "Taylor–Green vortex, Re = {}, periodic square, t = 0–{} L/U, CFL {}, α = {}, shifting {}",
        args.re,
        args.end_time,
        first.cfl,
        first.alpha,
        if first.shifting {
            format!("on (anti-clumping R = {})", args.anti_clumping)
        } else {
            "off".to_string()
        }
    );
    println!(
        "{:>6} {:>9} {:>7} {:>11} {:>11} {:>10} {:>9} {:>10} {:>10} {:>8}",
        "n",
        "particles",
        "steps",
        "decay rate",
        "exact",
        "rate err",
        "E/E_ex",
        "u L2 err",
        "p L2 err",
        "wall s"
    );
    for r in &reports {
        println!(
            "{:>6} {:>9} {:>7} {:>11.5} {:>11.5} {:>+9.2}% {:>9.4} {:>10.3e} {:>10.3e} {:>8.1}",
            r.resolution,
            r.particles,
            r.steps,
            r.decay_rate,
            r.decay_rate_exact,
            100.0 * r.decay_rate_error,
            r.energy_ratio,
            r.velocity_error,
            r.pressure_error,
            r.wall_s
        );
    }
    for w in reports.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        println!(
            "order {} → {}: decay rate {:.2}, velocity {:.2}, pressure {:.2}",
            a.resolution,
            b.resolution,
            observed_order(
                (a.resolution, a.decay_rate_error),
                (b.resolution, b.decay_rate_error)
            ),
            observed_order(
                (a.resolution, a.velocity_error),
                (b.resolution, b.velocity_error)
            ),
            observed_order(
                (a.resolution, a.pressure_error),
                (b.resolution, b.pressure_error)
            )
        );
    }
    Ok(())
}

fn validate_cylinder(args: CylinderArgs) -> Result<(), Failure> {
    use ryushi::validate::cylinder::{
        CylinderConfig, drag_reference, recirculation_reference, run_cylinder,
        write_cylinder_outputs,
    };
    let resolutions = if args.convergence {
        args.resolutions.clone()
    } else {
        vec![args.resolution]
    };
    if resolutions.is_empty() {
        return Err(bad_input("--resolutions (empty)", "one or more D/Δx"));
    }
    if !args.no_plot {
        create_out_dir(&args.out)?;
    }
    let mut reports = Vec::new();
    for &res in &resolutions {
        let mut cfg = if let Some(case) = &args.schafer_turek {
            if case == "2d-2" {
                CylinderConfig::schafer_turek_2d2(res)
            } else {
                CylinderConfig::schafer_turek(res)
            }
        } else {
            let mut cfg = CylinderConfig::new(args.re, res);
            cfg.length = args.length;
            cfg.width = args.width;
            cfg
        };
        cfg.pairwise_wall_velocity = pairwise_wall_velocity(&args.wall_velocity)?;
        cfg.body_fitted = args.body_fitted;
        if let Some(c) = args.cfl {
            cfg.cfl = c;
        }
        if let Some(a) = args.alpha {
            cfg.alpha = a;
        }
        match args.shifting {
            Some(c) if !(c.is_finite() && c >= 0.0) => {
                return Err(bad_input(format!("--shifting {c}"), "a coefficient C ≥ 0"));
            }
            Some(0.0) => cfg.shifting = None,
            Some(c) => {
                if let Some(s) = cfg.shifting.as_mut() {
                    s.coefficient = c;
                }
            }
            None => {}
        }
        if let (Some(form), Some(s)) = (&args.shifting_form, cfg.shifting.as_mut()) {
            s.form = if form == "velocity" {
                ryushi::fluid::ShiftingForm::Velocity
            } else {
                ryushi::fluid::ShiftingForm::PerStep
            };
        }
        if let Some(t) = args.end_time {
            cfg.end_time = t;
        }
        if let Some(t) = args.average_from {
            cfg.average_from = t;
        } else if args.end_time.is_some() {
            cfg.average_from = cfg.average_from.min(0.6 * cfg.end_time);
        }
        let mut next = 0.0;
        let (report, flow) = run_cylinder(&cfg, &mut |flow, cd, cl| {
            let t = flow.sim.time;
            if t >= next {
                next += 1.0;
                let c = flow.sim.open_flow_counts();
                eprintln!(
                    "cylinder Re {} D/Δx {}: t = {:.2} D/U, C_D (pairs) = {:.4}, C_L = {:+.4}, {} fluid particles, step {}",
                    cfg.re,
                    res,
                    t,
                    cd,
                    cl,
                    c.map_or(0, |c| c.fluid),
                    flow.sim.steps
                );
            }
        })
        .with_context(|| format!("validate cylinder at D/Δx = {res}"))?;
        if !args.no_plot {
            for f in write_cylinder_outputs(&report, &flow, &args.out)
                .context("writing the cylinder plots")?
            {
                eprintln!("wrote {}", f.display());
            }
        }
        reports.push(report);
    }
    if args.json {
        let v = if args.convergence {
            serde_json::json!({"benchmark": "cylinder_convergence", "re": args.re, "runs": reports})
        } else {
            serde_json::to_value(&reports[0]).context("serialising the result")?
        };
        println!("{v}");
        return Ok(());
    }
    match args.schafer_turek.as_deref() {
        Some("2d-2") => {
            print_schafer_turek_2d2(&reports);
            return Ok(());
        }
        Some(_) => {
            print_schafer_turek(&reports);
            return Ok(());
        }
        None => {}
    }
    let drag = drag_reference(args.re);
    let recirculation = recirculation_reference(args.re);
    println!(
        "flow past a cylinder, Re = {}, channel {} D × {} D (periodic across), cylinder 8 D from the inlet",
        args.re, args.length, args.width
    );
    println!(
        "{:>6} {:>10} {:>8} {:>10} {:>8} {:>8} {:>9} {:>10} {:>8}",
        "D/Δx",
        "particles",
        "C_D",
        "C_D pairs",
        "C_L amp",
        "St",
        "L_r/D",
        "fluid min–max",
        "wall s"
    );
    for r in &reports {
        println!(
            "{:>6} {:>10} {:>8.4} {:>10.4} {:>8.4} {:>8.4} {:>9.3} {:>6}–{:<6} {:>8.1}",
            r.resolution,
            r.particles,
            r.cd_mean,
            r.cd_pair,
            r.cl_amp,
            r.strouhal,
            r.recirculation_length,
            r.fluid_min,
            r.fluid_max,
            r.wall_s
        );
    }
    let fine = reports.last().expect("one run at least");
    let t = fine.negative_pressure;
    println!(
        "under tension at the end: lowest p {:.3} ρU², {:.1} % of the fluid at p < 0, closest pair there {:.2} Δx, {:.2} % of them closer than Δx/2 to a neighbour, kernel sum there {:.3}–{:.3}",
        t.min_pressure,
        100.0 * t.negative_fraction,
        t.closest_pair,
        100.0 * t.paired_fraction,
        t.number_density.0,
        t.number_density.1
    );
    println!(
        "reference: St (Williamson 1988) {:.4}{}{}",
        fine.strouhal_ref,
        drag.map_or(String::new(), |(a, b)| format!(
            ", C_D {a:.2}–{b:.2} (reference/cylinder_drag_reference.csv)"
        )),
        recirculation.map_or(String::new(), |(a, b)| format!(", L_r/D {a:.2}–{b:.2}"))
    );
    let (first, second) = fine.cd_halves;
    let apart = 100.0 * (second - first).abs() / (0.5 * (first + second)).abs();
    println!(
        "periodicity: mean C_D over the first and second half of the statistics window {first:.4} / {second:.4} ({apart:.2} % apart)"
    );
    let tolerance = ryushi::validate::cylinder::HALVES_TOLERANCE;
    if apart.is_nan() || apart > tolerance {
        println!(
            "warning: the two halves' mean drag differ by more than {tolerance} %: the flow may still be developing (a later --end-time)"
        );
    }
    if fine.strouhal > 0.0 {
        println!(
            "St error {:+.2} % against Williamson (from {:.1} shedding periods in the statistics window)",
            100.0 * (fine.strouhal / fine.strouhal_ref - 1.0),
            fine.window_periods
        );
        if fine.window_periods < ryushi::validate::cylinder::MIN_WINDOW_PERIODS {
            println!(
                "warning: fewer than {} periods in the statistics window: the spectrum resolves St only to about 1/{:.1} of itself (a later --end-time or an earlier --average-from)",
                ryushi::validate::cylinder::MIN_WINDOW_PERIODS,
                fine.window_periods
            );
        }
    } else if args.re >= 47.0 {
        let window = fine.window;
        println!(
            "no vortex shedding found in the statistics window: its {:.1} D/U hold {:.1} periods of Williamson's St; a shedding lift must show at least 2 periods and a 1 D/U-averaged amplitude above 0.02 (a later --end-time or an earlier --average-from)",
            window,
            window * fine.strouhal_ref
        );
    }
    if let Some((a, b)) = drag {
        let mid = 0.5 * (a + b);
        println!(
            "C_D error {:+.2} % against the middle of the band",
            100.0 * (fine.cd_mean / mid - 1.0)
        );
    }
    if reports.len() >= 2 {
        let (a, b) = (&reports[reports.len() - 2], fine);
        println!(
            "C_D change between the two finest resolutions: {:+.2} %",
            100.0 * (b.cd_mean / a.cd_mean - 1.0)
        );
    }
    Ok(())
}

fn validate_rheology(args: RheologyArgs) -> Result<(), Failure> {
    use ryushi::validate::rheology::collapse::{collapse_case, run_collapse};
    use ryushi::validate::rheology::poiseuille::{channel_case, run_channel};
    use ryushi::validate::rheology::{
        CASES, CHANNEL_TOLERANCE, COLLAPSE_TOLERANCE, write_channel_outputs, write_deposit,
        write_runout_plot,
    };
    let mut names: Vec<&str> = Vec::new();
    for c in &args.case {
        match c.as_str() {
            "all" => names.extend(CASES),
            name if CASES.contains(&name) => names.push(name),
            other => {
                return Err(bad_input(
                    format!("--case {other}"),
                    "bingham_poiseuille, herschel_bulkley_poiseuille, granular_collapse, vertical_cut, viscous_coiling or all",
                ));
            }
        }
    }
    names.dedup();
    if let Some(a) = args.aspects.iter().find(|a| !(**a > 0.0 && **a <= 20.0)) {
        return Err(bad_input(
            format!("--aspects {a}"),
            "aspect ratios in (0, 20]",
        ));
    }
    if !args.no_plot {
        create_out_dir(&args.out)?;
    }
    let mut channels = Vec::new();
    let mut collapses = Vec::new();
    let mut cut = None;
    let mut coiling = None;
    for name in names {
        if name == "viscous_coiling" {
            use ryushi::validate::rheology::coiling::{
                CoilingConfig, run_coiling, write_coiling_outputs,
            };
            let cfg = CoilingConfig {
                across: args.coiling_resolution,
                end_time: args.coiling_end_time,
                ..CoilingConfig::default()
            };
            let mut next = 0.0;
            let (result, sim) = run_coiling(&cfg, &mut |sim, r| {
                if sim.time >= next {
                    next += 0.05;
                    eprintln!(
                        "viscous coiling: t = {:.3} s, {} particles, max |u| = {:.3} m/s, viscous iterations {}, PPE {}",
                        r.time,
                        sim.particles.len(),
                        r.max_speed,
                        r.viscous_iterations,
                        r.ppe_iterations
                    );
                }
            })
            .with_context(|| {
                format!(
                    "validate rheology viscous_coiling --coiling-resolution {}",
                    args.coiling_resolution
                )
            })?;
            if !args.no_plot {
                for f in write_coiling_outputs(&result, &sim, &args.out)
                    .context("writing the coiling plots")?
                {
                    eprintln!("wrote {}", f.display());
                }
            }
            coiling = Some(result);
            continue;
        }
        if name == "vertical_cut" {
            use ryushi::validate::rheology::vertical_cut::{
                CutConfig, CutFlowConfig, run_vertical_cut,
            };
            let (low, high) = (args.cut_heights[0], args.cut_heights[1]);
            if !(low > 0.0 && low < high && high.is_finite()) {
                return Err(bad_input(
                    format!("--cut-heights {low},{high}"),
                    "two heights in c/γ, 0 < low < high",
                ));
            }
            let cfg = CutConfig {
                per_height: args.cut_resolution,
                ..CutConfig::default()
            };
            let out = (!args.no_plot).then_some(args.out.as_path());
            let report = run_vertical_cut(
                &cfg,
                &CutFlowConfig::default(),
                (low, high, args.cut_bisections),
                out,
                &mut |line| eprintln!("{line}"),
            )
            .with_context(|| {
                format!(
                    "validate rheology vertical_cut --cut-resolution {}",
                    args.cut_resolution
                )
            })?;
            cut = Some(report);
            continue;
        }
        if name == "granular_collapse" {
            for &a in &args.aspects {
                let cfg = collapse_case(a, args.collapse_resolution);
                let mut next = 0.0;
                let (result, sim) = run_collapse(&cfg, &mut |sim, r| {
                    if sim.time >= next {
                        next += 0.05;
                        eprintln!(
                            "granular collapse a = {a}: t = {:.3} s, max |u| = {:.4} m/s, ν_max = {:.3e} m²/s, viscous iterations {}",
                            r.time, r.max_speed, r.max_viscosity, r.viscous_iterations
                        );
                    }
                })
                .with_context(|| format!("validate rheology granular_collapse a = {a}"))?;
                if !args.no_plot {
                    for f in write_deposit(&result, &sim, &args.out)
                        .context("writing the deposit plot")?
                    {
                        eprintln!("wrote {}", f.display());
                    }
                }
                collapses.push(result);
            }
            if !args.no_plot && !collapses.is_empty() {
                let f =
                    write_runout_plot(&collapses, &args.out).context("writing the run-out plot")?;
                eprintln!("wrote {}", f.display());
            }
            continue;
        }
        let cfg = channel_case(name, args.resolution)
            .with_context(|| format!("--case {name} --resolution {}", args.resolution))?;
        let mut next = 0.0;
        let result = run_channel(&cfg, &mut |r| {
            if r.time >= next {
                next += cfg.max_time / 20.0;
                eprintln!(
                    "{name}: t = {:.2} s, max |u| = {:.5} m/s, ν_max = {:.3e} m²/s, viscous iterations {}, PPE {}",
                    r.time, r.max_speed, r.max_viscosity, r.viscous_iterations, r.ppe_iterations
                );
            }
        })
        .with_context(|| format!("validate rheology {name}"))?;
        if !args.no_plot {
            for f in write_channel_outputs(&cfg, &result, &args.out)
                .context("writing the rheology plots")?
            {
                eprintln!("wrote {}", f.display());
            }
        }
        channels.push(result);
    }
    let collapse_error = |r: &ryushi::validate::rheology::collapse::CollapseResult| {
        (r.runout / r.expected - 1.0).abs()
    };
    if args.json {
        let mut results: Vec<serde_json::Value> = Vec::new();
        for r in &channels {
            results.push(serde_json::to_value(r).context("serialising the result")?);
        }
        for r in &collapses {
            let mut v = serde_json::to_value(r).context("serialising the result")?;
            v["name"] = serde_json::json!(format!("granular_collapse_a{}", r.aspect));
            v["measured"] = serde_json::json!(r.runout);
            results.push(v);
        }
        if let Some(c) = &cut {
            results.push(serde_json::to_value(c).context("serialising the result")?);
        }
        if let Some(c) = &coiling {
            results.push(serde_json::to_value(c).context("serialising the result")?);
        }
        let v = serde_json::json!({"benchmark": "rheology", "results": results});
        println!("{v}");
    } else {
        if !channels.is_empty() {
            println!(
                "{:<28} {:>7} {:>10} {:>10} {:>9} {:>9} {:>9} {:>7} {:>8}",
                "case",
                "across",
                "u_plug",
                "analytic",
                "L∞/u",
                "plug",
                "analytic",
                "steps",
                "wall s"
            );
        }
        for r in &channels {
            println!(
                "{:<28} {:>7} {:>10.5} {:>10.5} {:>8.2}% {:>9.4} {:>9.4} {:>7} {:>8.1}",
                r.name,
                r.across,
                r.measured,
                r.expected,
                100.0 * r.linf_error,
                r.plug_width,
                r.plug_width_expected,
                r.steps,
                r.wall_s
            );
        }
        if !channels.is_empty() {
            println!(
                "criterion: L∞ velocity error within {:.0} % of the plug speed (issue 9)",
                100.0 * CHANNEL_TOLERANCE
            );
        }
        if !collapses.is_empty() {
            println!(
                "{:<28} {:>7} {:>9} {:>10} {:>7} {:>8} {:>7} {:>8} {:>8} {:>8} {:>10} {:>20} {:>8} {:>8}",
                "granular collapse",
                "across",
                "run-out",
                "Lajeunesse",
                "error",
                "Lube",
                "error",
                "H∞/L₀",
                "at 5 d",
                "at 10 d",
                "connected",
                "furthest (detached)",
                "stopped",
                "wall s"
            );
        }
        for r in &collapses {
            println!(
                "{:<28} {:>7} {:>9} {:>10.3} {:>6.1}% {:>8.3} {:>6.1}% {:>8.3} {:>8} {:>8} {:>10.3} {:>20} {:>8} {:>8.1}",
                format!("a = {}", r.aspect),
                r.across,
                format!("{}{:.3}", if r.reached_wall { "≥ " } else { "" }, r.runout),
                r.expected,
                100.0 * (r.runout / r.expected - 1.0),
                r.expected_lube,
                100.0 * (r.runout / r.expected_lube - 1.0),
                r.height,
                r.runout_5d.map_or("—".to_string(), |v| format!("{v:.3}")),
                r.runout_10d.map_or("—".to_string(), |v| format!("{v:.3}")),
                r.connected_runout,
                format!("{:.2} ({})", r.furthest_runout, r.detached),
                r.stopped,
                r.wall_s
            );
        }
        if !collapses.is_empty() {
            println!(
                "criterion: the deposit's run-out (the front of its thickness profile over 4 Δx windows, down to half a particle layer) within {:.0} % of Lajeunesse et al. (2005) (issue 9); \"at 5 d\", \"at 10 d\": the same profile's front where it falls below 5 and 10 grain diameters; \"connected\": the front of its largest set of particles linked by pairs closer than 1.5 Δx",
                100.0 * COLLAPSE_TOLERANCE
            );
            if collapses.iter().any(|r| r.reached_wall) {
                println!(
                    "≥: the deposit reached the tank's far wall; its run-out is at least this"
                );
            }
        }
    }
    if !args.json {
        if let Some(c) = &cut {
            print_vertical_cut(c);
        }
        if let Some(c) = &coiling {
            print_coiling(c);
        }
    }
    if let Some(c) = coiling.as_ref().filter(|c| !c.coils) {
        return Err(Failure {
            code: 1,
            error: anyhow::anyhow!(
                "viscous coiling: the jet {} (criterion: at least {} steady turns of the rope's foot around the coil's axis)",
                match (&c.buckled_at, &c.rate) {
                    (None, _) => "never buckled".to_string(),
                    (Some(t), None) =>
                        format!("buckled at t = {t:.3} s but left too short a window"),
                    (Some(t), Some(r)) => format!(
                        "buckled at t = {t:.3} s, then made {:.2} turns (R² {:.3}, inner radius {:.2} of the mean)",
                        r.turns,
                        r.r_squared,
                        r.inner_radius / r.radius
                    ),
                },
                ryushi::validate::rheology::coiling::MIN_TURNS
            ),
        });
    }
    if let Some(c) = cut.as_ref().filter(|c| !c.passes()) {
        return Err(Failure {
            code: 1,
            error: anyhow::anyhow!(
                "vertical cut: stands at the lowest height {}, fails at the highest {}, critical height {:.3} c/γ ({:+.1} % from {:.2}; limit {:.0} %)",
                c.stands_at_low,
                c.fails_at_high,
                c.measured,
                100.0 * c.error,
                c.expected,
                100.0 * ryushi::validate::rheology::vertical_cut::CUT_TOLERANCE
            ),
        });
    }
    if let Some(r) = channels.iter().find(|r| r.linf_error > CHANNEL_TOLERANCE) {
        return Err(Failure {
            code: 1,
            error: anyhow::anyhow!(
                "{}: L∞ velocity error {:.2} % of the plug speed exceeds {:.0} %",
                r.name,
                100.0 * r.linf_error,
                100.0 * CHANNEL_TOLERANCE
            ),
        });
    }
    if let Some(r) = collapses
        .iter()
        .find(|r| collapse_error(r) > COLLAPSE_TOLERANCE)
    {
        return Err(Failure {
            code: 1,
            error: anyhow::anyhow!(
                "granular collapse a = {}: run-out {:.3} is {:+.1} % from Lajeunesse et al.'s {:.3} (limit {:.0} %)",
                r.aspect,
                r.runout,
                100.0 * (r.runout / r.expected - 1.0),
                r.expected,
                100.0 * COLLAPSE_TOLERANCE
            ),
        });
    }
    Ok(())
}

/// The coiling jet's set-up, rotation and the regime scalings as a table.
fn print_coiling(c: &ryushi::validate::rheology::coiling::CoilingResult) {
    let cfg = &c.config;
    println!(
        "viscous coiling: d = {} mm square nozzle ({} particles across), H = {} mm, U₀ = {} m/s, ν = {} m²/s, ρ = {} kg/m³ (Re = {:.3}, Ĥ = H (g/ν²)^(1/3) = {:.2}, Π₁ = {:.1}, gH²/(3νU₀) = {:.2})",
        1e3 * cfg.nozzle,
        cfg.across,
        1e3 * cfg.height,
        cfg.speed,
        cfg.viscosity,
        cfg.density,
        c.reynolds,
        c.height_number,
        c.pi1,
        c.gravity_number
    );
    match (&c.buckled_at, &c.rate) {
        (Some(t), Some(r)) => {
            println!(
                "buckled at t = {t:.3} s; window {:.3}–{:.3} s: {:.2} turns, Ω = {:.2} rad/s ({:.3} Hz, {}), R² {:.4}, coil radius {:.2} mm (inner {:.2} mm)",
                r.window.0,
                r.window.1,
                r.turns,
                r.omega.abs(),
                c.frequency,
                if r.omega > 0.0 {
                    "anticlockwise"
                } else {
                    "clockwise"
                },
                r.r_squared,
                1e3 * r.radius,
                1e3 * r.inner_radius
            );
            println!(
                "rope above the coil: U₁ = {:.3} m/s, a₁ = {:.3} mm",
                c.rope_speed,
                1e3 * c.rope_radius
            );
            println!(
                "{:<34} {:>10} {:>10}",
                "scaling (Ribe 2004)", "Ω (rad/s)", "ours / it"
            );
            for (name, w) in [
                ("viscous Ω_V = U₁/H", c.omega_viscous),
                ("gravitational (gQ³/νa₁⁸)^¼", c.omega_gravitational),
                ("inertial (Q⁴/νa₁¹⁰)^⅓", c.omega_inertial),
            ] {
                println!("{:<34} {:>10.2} {:>10.3}", name, w, r.omega.abs() / w);
            }
        }
        (Some(t), None) => println!("buckled at t = {t:.3} s; too short a window for a rate"),
        (None, _) => println!("the jet never buckled"),
    }
    println!(
        "coils: {} ({} fluid particles, {} steps, {:.0} s)",
        if c.coils { "yes" } else { "no" },
        c.particles,
        c.steps,
        c.wall_s
    );
}

/// The vertical cut's sweep, critical height and flow as a table.
fn print_vertical_cut(c: &ryushi::validate::rheology::vertical_cut::CutReport) {
    use ryushi::validate::rheology::vertical_cut::{
        CRITICAL_STABILITY_NUMBER, LOWER_BOUND_STABILITY_NUMBER,
    };
    println!(
        "vertical cut (φ = 0 TLSPH soil, {} particles across H)",
        c.per_height
    );
    println!(
        "{:>12} {:>8} {:>14} {:>16} {:>9} {:>7} {:>8}",
        "H (c/γ)", "result", "crest / H", "at full g / H", "yielded", "steps", "wall s"
    );
    let mut runs = c.sweep.runs.clone();
    runs.sort_by(|a, b| a.height.total_cmp(&b.height));
    for o in &runs {
        println!(
            "{:>12.4} {:>8} {:>14.5} {:>16.5} {:>8.0}% {:>7} {:>8.1}",
            o.height,
            o.verdict(),
            o.crest_displacement,
            o.crest_at_full_gravity,
            100.0 * o.yielded_fraction,
            o.steps,
            o.wall_s
        );
    }
    println!(
        "critical height {:.3} c/γ (between {:.4} and {:.4}); limit analysis {:.2} (Taylor 1948, Chen 1975) with Pastor's lower bound {:.2}: {:+.1} %",
        c.measured,
        c.sweep.bracket.0,
        c.sweep.bracket.1,
        CRITICAL_STABILITY_NUMBER,
        LOWER_BOUND_STABILITY_NUMBER,
        100.0 * c.error
    );
    if let Some(f) = &c.flow {
        println!(
            "after the phase change of the highest cut: {} particles became fluid, {} frozen; flowed {:.3} s ({} steps), run-out {:.3} H beyond the face, {}; fluid mass error {:.1e}",
            f.converted,
            f.frozen,
            f.sim_time,
            f.steps,
            f.runout,
            if f.stopped {
                "came to rest"
            } else {
                "still moving at the time limit"
            },
            f.mass_error
        );
    }
}

fn validate_rigid(args: RigidArgs) -> Result<(), Failure> {
    use ryushi::validate::rigid::{RigidConfig, run_rigid};
    if args.resolution < 4 {
        return Err(bad_input(
            format!("--resolution {}", args.resolution),
            "at least 4 particles across",
        ));
    }
    let cfg = RigidConfig {
        dry: ryushi::validate::rigid::DryConfig {
            resolution: args.resolution,
            ..Default::default()
        },
        fluid: args.fluid,
        only: args.only,
        falling_resolutions: args.falling_resolutions,
        falling_time: args.falling_time,
        floating_time: args.floating_time,
        falling_from: args.falling_from,
        ..RigidConfig::default()
    };
    create_out_dir(&args.out)?;
    let report =
        run_rigid(&cfg, &args.out, &mut |line| eprintln!("{line}")).context("validate rigid")?;
    let json = write_results_json(&args.out, &report)?;
    if args.json {
        println!("{json}");
    } else {
        println!(
            "{:<22} {:>14} {:>14} {:>10}",
            "benchmark", "measured", "expected", "error"
        );
        for r in &report.results {
            // A falling body has no expected value: its score is the spread of its
            // trajectories against the finest resolution (the issue asks for 5 %).
            let (expected, err) = match r.spread {
                Some(spread) => (
                    "spread <= 5 %".to_string(),
                    format!("{:.2} %", 100.0 * spread),
                ),
                None if r.expected != 0.0 => (
                    format!("{:.6e}", r.expected),
                    format!("{:+.3} %", 100.0 * (r.measured - r.expected) / r.expected),
                ),
                None => (format!("{:.6e}", r.expected), format!("{:.2e}", r.measured)),
            };
            println!(
                "{:<22} {:>14.6e} {:>14} {:>10}",
                r.name, r.measured, expected, err
            );
            for (what, v) in &r.details {
                println!("    {what}: {v:.6}");
            }
        }
        println!("wall time {:.1} s", report.wall_s);
    }
    // A falling body whose run stopped (a failed step) has its trajectory up to there in the
    // outputs; the command still fails.
    let stopped: Vec<String> = report
        .trajectories
        .iter()
        .filter_map(|t| {
            t.stopped.as_ref().map(|why| {
                let end = t.samples.last().map_or(0.0, |s| s.0);
                format!(
                    "falling {} at D/Δx = {} stopped at t = {end:.4} s: {why}",
                    t.name, t.resolution
                )
            })
        })
        .collect();
    if !stopped.is_empty() {
        return Err(Failure {
            code: 1,
            error: anyhow::anyhow!("validate rigid: {}", stopped.join("; ")),
        });
    }
    Ok(())
}

fn validate_dambreak(args: DambreakArgs) -> Result<(), Failure> {
    use ryushi::fluid::FreeSurface;
    use ryushi::validate::dambreak::{DamBreakConfig, plot_front, plot_snapshot, run_dambreak};
    let mut cfg = DamBreakConfig::new(args.nx);
    cfg.laplacian =
        ryushi::operators::LaplacianModel::from_name(&args.laplacian).context("--laplacian")?;
    cfg.free_surface = match args.detection.as_str() {
        "kernel_sum" => FreeSurface::kernel_sum(args.threshold.unwrap_or(0.95)),
        "position_divergence" => FreeSurface::position_divergence(args.threshold.unwrap_or(1.5)),
        other => {
            return Err(bad_input(
                format!("--detection {other}"),
                "kernel_sum or position_divergence",
            ));
        }
    };
    cfg.free_surface.scan = match args.scan.as_str() {
        "on" => true,
        "off" => false,
        other => return Err(bad_input(format!("--scan {other}"), "on or off")),
    };
    if !(args.end_time.is_finite() && args.end_time > 0.0) {
        return Err(bad_input(
            format!("--end-time {}", args.end_time),
            "a positive time in seconds",
        ));
    }
    cfg.end_time = args.end_time;
    cfg.front_only = args.front_only;
    if !(args.cfl.is_finite() && args.cfl > 0.0 && args.cfl <= 1.0) {
        return Err(bad_input(
            format!("--cfl {}", args.cfl),
            "a CFL number in (0, 1]",
        ));
    }
    cfg.cfl = args.cfl;
    if !(args.alpha.is_finite() && args.alpha >= 0.0) {
        return Err(bad_input(format!("--alpha {}", args.alpha), "α ≥ 0"));
    }
    cfg.alpha = args.alpha;
    {
        use ryushi::case::validate::band_completion_name;
        use ryushi::fluid::BandCompletion;
        let choices = [BandCompletion::Hydrostatic, BandCompletion::LastGradient];
        cfg.band_completion = choices
            .into_iter()
            .find(|&b| band_completion_name(b) == args.band_completion)
            .ok_or_else(|| {
                bad_input(
                    format!("--band-completion {}", args.band_completion),
                    "hydrostatic or last_gradient",
                )
            })?;
    }
    if !(args.collision.is_finite() && (0.0..1.0).contains(&args.collision)) {
        return Err(bad_input(
            format!("--collision {}", args.collision),
            "a fraction of the spacing in [0, 1) (0: off)",
        ));
    }
    if !(args.restitution.is_finite() && (0.0..=1.0).contains(&args.restitution)) {
        return Err(bad_input(
            format!("--restitution {}", args.restitution),
            "a coefficient of restitution in [0, 1]",
        ));
    }
    cfg.fluid_collision = (args.collision > 0.0).then_some(ryushi::fluid::FluidCollision {
        distance: args.collision,
        restitution: args.restitution,
    });
    if !args.no_plot {
        create_out_dir(&args.out)?;
    }
    let snapshot_times: Vec<f64> = if args.no_plot {
        Vec::new()
    } else {
        vec![1.0, 2.0, 3.0, 4.0, 6.0]
    };
    let mut last = 0usize;
    let out = args.out.clone();
    let (r, _) = run_dambreak(
        &cfg,
        &snapshot_times,
        &mut |s| {
            if s.step >= last + 50 || s.step == 1 {
                last = s.step;
                eprintln!(
                    "step {:>6}  t = {:.4} s  dt = {:.2e}  |u|max = {:.3}  surface {}  density error = {:.2e}  PPE {} its",
                    s.step, s.time, s.dt, s.max_speed, s.surface_particles, s.density_error, s.ppe_iterations
                );
            }
        },
        &mut |t, sim| {
            let f = plot_snapshot(sim, t, &out)?;
            eprintln!("plot: {}", f.display());
            Ok(())
        },
    )
    .context("validate dambreak")?;
    if args.json {
        let mut v = serde_json::to_value(&r).context("serialising the result")?;
        if let Some(o) = v.as_object_mut() {
            o.remove("front");
            o.remove("height");
            o.remove("probe");
        }
        println!("{v}");
    } else {
        println!(
            "dam break, a = 0.146 m, {} × {} fluid particles ({} in all), detection {} < {}",
            r.nx,
            2 * r.nx,
            r.particles,
            cfg.free_surface.criterion.name(),
            cfg.free_surface.criterion.threshold()
        );
        println!(
            "
{:>6} {:>8} {:>8}",
            "T", "Z", "H"
        );
        let mut next = 0.0;
        for (f, h) in r.front.iter().zip(&r.height) {
            if f.0 >= next {
                println!("{:>6.2} {:>8.3} {:>8.3}", f.0, f.1, h.1);
                next += 0.25;
            }
        }
        println!(
            "
front vs Martin & Moyce (n² = 2, {} points, T ≤ 3): RMS {:.3} a, max {:.3} a (Koshizuka & Oka's experiment: RMS {:.3} a)
front vs Koshizuka & Oka's MPS simulation (T ≤ 3): RMS {:.3} a",
            r.front_points, r.front_rms, r.front_max, r.experiment_scatter, r.front_rms_mps
        );
        println!(
            "volume error max {:.2e}; {} steps to T = {:.2} (t = {:.3} s{}), {}, {:.1} s wall, {:.1} PPE iterations per step",
            r.volume_error_max,
            r.steps,
            r.t_end,
            r.sim_time,
            if r.stopped.is_some() {
                ", stopped early"
            } else {
                ""
            },
            match (r.reached_wall, r.front.last()) {
                (true, Some(f)) => format!("front at the far wall at T = {:.2}", f.0),
                _ => "front short of the far wall".to_string(),
            },
            r.wall_s,
            r.mean_ppe_iterations
        );
        println!(
            "far-wall probe (y = {} a): peak {:.0} Pa at t = {:.3} s ({:.1} × the at-rest hydrostatic {:.0} Pa); largest after t = 1 s: {:.2} × the at-rest hydrostatic, {:.2} × that of the water standing at the wall then",
            ryushi::validate::dambreak::PROBE_HEIGHT,
            r.probe_peak,
            r.probe_peak_time,
            r.probe_peak / r.probe_hydrostatic,
            r.probe_hydrostatic,
            r.probe_late_peak_ratio,
            r.probe_late_peak_ratio_local
        );
        println!(
            "fluid particles outside the tank at the end: {}",
            r.particles_outside
        );
    }
    if !args.no_plot {
        use ryushi::validate::dambreak::{plot_probe, write_histories};
        let f = plot_front(&r, &args.out).context("drawing the front plot")?;
        eprintln!("plot: {}", f.display());
        let f = plot_probe(&r, &args.out).context("drawing the probe plot")?;
        eprintln!("plot: {}", f.display());
        write_histories(&r, &args.out).context("writing front.csv and probe.csv")?;
    }
    match r.stopped {
        Some(why) => Err(Failure {
            code: 1,
            error: anyhow::anyhow!(
                "validate dambreak: the run stopped at t = {:.3} s, before --end-time {} s: {why}",
                r.sim_time,
                args.end_time
            ),
        }),
        None => Ok(()),
    }
}

fn validate_cavity(args: CavityArgs) -> Result<(), Failure> {
    use ryushi::operators::{GradientModel, LaplacianModel};
    use ryushi::validate::cavity::{CavityConfig, plot_cavity, run_cavity_with_state};
    let mut cfg = CavityConfig::new(args.re, args.nx);
    cfg.laplacian = LaplacianModel::from_name(&args.laplacian).context("--laplacian")?;
    cfg.gradient = GradientModel::from_name(&args.gradient).context("--gradient")?;
    cfg.alpha = args.alpha;
    cfg.cfl = args.cfl;
    if !(args.alpha.is_finite() && args.alpha >= 0.0) {
        return Err(bad_input(format!("--alpha {}", args.alpha), "α ≥ 0"));
    }
    cfg.alpha = args.alpha;
    cfg.viscous_number = args.viscous_number;
    cfg.krylov.relative_tolerance = residual_tolerance(args.tolerance)?;
    cfg.krylov.preconditioner = match args.preconditioner.as_str() {
        "jacobi" => ryushi::linalg::Preconditioner::Jacobi,
        "amg" => ryushi::linalg::Preconditioner::Amg,
        other => {
            return Err(bad_input(
                format!("--preconditioner {other}"),
                "jacobi or amg",
            ));
        }
    };
    cfg.pairwise_wall_velocity = pairwise_wall_velocity(&args.wall_velocity)?;
    if args.no_shifting {
        cfg.shifting = None;
    }
    if let Some(t) = args.max_time {
        if !(t.is_finite() && t > 0.0) {
            return Err(bad_input(format!("--max-time {t}"), "a positive time"));
        }
        cfg.max_time = t;
    }
    let mut last_print = 0.0;
    let (r, sim) = run_cavity_with_state(&cfg, &mut |s| {
        if s.time - last_print >= 0.5 || s.step == 1 {
            last_print = s.time;
            eprintln!(
                "step {:>6}  t = {:>7.3}  dt = {:.2e}  |u|max = {:.3}  KE = {:.5e}  max|div u| = {:.2e}  density error = {:.2e}  PPE {} its ({:.1e})",
                s.step, s.time, s.dt, s.max_speed, s.kinetic_energy, s.max_divergence, s.density_error, s.ppe_iterations, s.ppe_residual
            );
        }
    })
    .context("validate cavity")?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&r).context("serialising the result")?
        );
    } else {
        println!(
            "lid-driven cavity, Re = {}, {} × {} fluid particles, Laplacian {}, gradient {}",
            r.re, r.nx, r.nx, r.laplacian, r.gradient
        );
        println!("\nu/U on x = 0.5                     v/U on y = 0.5");
        println!(
            "{:>8} {:>9} {:>9} {:>9}   {:>8} {:>9} {:>9} {:>9}",
            "y", "ours", "Ghia", "diff", "x", "ours", "Ghia", "diff"
        );
        for (u, v) in r.u_profile.iter().zip(&r.v_profile) {
            println!(
                "{:>8.4} {:>9.5} {:>9.5} {:>9.5}   {:>8.4} {:>9.5} {:>9.5} {:>9.5}",
                u.s,
                u.ours,
                u.ghia,
                u.ours - u.ghia,
                v.s,
                v.ours,
                v.ghia,
                v.ours - v.ghia
            );
        }
        println!(
            "\nerror over the 15 interior points (/U): u RMS {:.4}, max {:.4}; v RMS {:.4}, max {:.4}",
            r.u_rms, r.u_max, r.v_rms, r.v_max
        );
        println!(
            "{} steps to t = {:.2} ({}), {:.1} s wall, {} particles, {:.3e} particle-steps/s, {:.1} PPE iterations per step",
            r.steps,
            r.sim_time,
            if r.steady { "steady" } else { "time limit" },
            r.wall_s,
            r.particles,
            r.particle_steps_per_s,
            r.mean_ppe_iterations
        );
    }
    eprintln!("phases: {}", phase_shares(&r.phases, r.wall_s));
    if !args.no_plot {
        create_out_dir(&args.out)?;
        for f in plot_cavity(&sim, &r, &args.out).context("drawing the cavity plots")? {
            eprintln!("plot: {}", f.display());
        }
    }
    Ok(())
}

fn bench(args: BenchArgs) -> Result<(), Failure> {
    use ryushi::fluid::PhaseTimes;
    use ryushi::operators::LaplacianModel;
    use ryushi::validate::cavity::{CavityConfig, build_cavity};
    use std::time::Instant;
    if args.steps == 0 {
        return Err(bad_input("--steps 0", "at least one step"));
    }
    let mut cfg = CavityConfig::new(args.re, args.nx);
    cfg.laplacian = LaplacianModel::from_name(&args.laplacian).context("--laplacian")?;
    if let Some(c) = args.cfl {
        cfg.cfl = c;
    }
    if let Some(c) = args.viscous_number {
        cfg.viscous_number = c;
    }
    if let Some(t) = args.tolerance {
        cfg.krylov.relative_tolerance = residual_tolerance(t)?;
    }
    if let Some(t) = args.time {
        if !(t.is_finite() && t > 0.0) {
            return Err(bad_input(
                format!("--time {t}"),
                "a positive simulated time",
            ));
        }
    }
    let mut sim = build_cavity(&cfg).context("bench")?;
    if args.time.is_none() {
        sim.step().context("bench: warm-up step")?;
    }
    let mut phases = PhaseTimes::default();
    let mut iterations = 0;
    let mut steps = 0;
    let start = Instant::now();
    while match args.time {
        Some(t) => sim.time < t - 1e-12,
        None => steps < args.steps,
    } {
        let r = sim.step().context("bench")?;
        phases.add(&r.phases);
        iterations += r.ppe_iterations;
        steps += 1;
    }
    let wall = start.elapsed().as_secs_f64();
    let n = sim.particles.len();
    let share = |t: f64| 100.0 * t / wall;
    let rate = (n * steps) as f64 / wall;
    let mean_its = iterations as f64 / steps as f64;
    let errors = match args.time {
        Some(_) => {
            use ryushi::validate::cavity::{SampleFit, compare_with_ghia, profile_errors};
            let (u, v) = compare_with_ghia(&sim, args.re, SampleFit::Quadratic).context("bench")?;
            Some((profile_errors(&u).0, profile_errors(&v).0))
        }
        None => None,
    };
    if args.json {
        let v = serde_json::json!({
            "benchmark": "bench", "case": "cavity", "re": args.re, "nx": args.nx, "laplacian": cfg.laplacian.name(),
            "particles": n, "steps": steps, "sim_time": sim.time, "cfl": cfg.cfl,
            "tolerance": cfg.krylov.relative_tolerance, "wall_s": wall, "particle_steps_per_s": rate,
            "u_rms": errors.map(|e| e.0), "v_rms": errors.map(|e| e.1),
            "mean_ppe_iterations": mean_its,
            "share": {"neighbours": share(phases.neighbours), "operators": share(phases.operators),
                      "ppe_assembly": share(phases.assembly), "ppe_solve": share(phases.solve), "rest": share(phases.rest)},
            "phases_sum_over_wall": phases.total() / wall,
            "threads": rayon::current_num_threads(),
        });
        println!("{v}");
    } else {
        println!(
            "cavity Re = {}, {} × {} fluid, {} particles, Laplacian {}, {} threads",
            args.re,
            args.nx,
            args.nx,
            n,
            cfg.laplacian.name(),
            rayon::current_num_threads()
        );
        println!(
            "{} steps (to t = {:.3}, CFL {}, PPE tolerance {:e}) in {:.3} s: {:.3e} particle-steps/s, {:.1} PPE iterations per step",
            steps, sim.time, cfg.cfl, cfg.krylov.relative_tolerance, wall, rate, mean_its
        );
        if let Some((u, v)) = errors {
            println!("centreline RMS error against Ghia et al. (1982): u {u:.4}, v {v:.4}");
        }
        println!(
            "{} (phases sum to {:.1} % of the wall time)",
            phase_shares(&phases, wall),
            100.0 * phases.total() / wall
        );
    }
    Ok(())
}

/// The share of `wall` seconds spent in each phase of the solver's steps, as printed by
/// `run`, `bench` and `validate cavity`.
fn phase_shares(ph: &ryushi::fluid::PhaseTimes, wall: f64) -> String {
    let share = |t: f64| 100.0 * t / wall.max(1e-9);
    format!(
        "neighbours {:.1} %, operator weights {:.1} %, PPE assembly {:.1} %, PPE solve {:.1} %, rest {:.1} %",
        share(ph.neighbours),
        share(ph.operators),
        share(ph.assembly),
        share(ph.solve),
        share(ph.rest)
    )
}

/// `--wall-velocity`: `pairwise` (Morris et al. 1997) is true, `adami` false.
fn pairwise_wall_velocity(flag: &str) -> Result<bool, Failure> {
    match flag {
        "adami" => Ok(false),
        "pairwise" => Ok(true),
        other => Err(bad_input(
            format!("--wall-velocity {other}"),
            "adami or pairwise",
        )),
    }
}

/// A bad command-line value: exit code 2 with what was given and what is allowed.
fn bad_input(what: impl Into<String>, expected: &str) -> Failure {
    anyhow::Error::new(ryushi::Error::invalid(what, expected)).into()
}

/// `--tolerance`: a relative residual in (0, 1).
fn residual_tolerance(t: f64) -> Result<f64, Failure> {
    if t.is_finite() && t > 0.0 && t < 1.0 {
        Ok(t)
    } else {
        Err(bad_input(
            format!("--tolerance {t}"),
            "a relative residual in (0, 1)",
        ))
    }
}

/// Creates the output folder (an I/O error names it).
/// Writes `report` as JSON to `DIR/results.json` and returns the JSON text.
fn write_results_json(
    dir: &std::path::Path,
    report: &impl serde::Serialize,
) -> Result<String, Failure> {
    let json = serde_json::to_string(report).context("serialising the results")?;
    let results_path = dir.join("results.json");
    std::fs::write(&results_path, &json)
        .map_err(|source| ryushi::Error::Io {
            path: results_path,
            source,
        })
        .context("writing results.json")?;
    Ok(json)
}

fn create_out_dir(dir: &std::path::Path) -> Result<(), Failure> {
    std::fs::create_dir_all(dir)
        .map_err(|source| ryushi::Error::Io {
            path: dir.to_path_buf(),
            source,
        })
        .context("creating the output folder")?;
    Ok(())
}
