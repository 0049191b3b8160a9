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
}

#[derive(Subcommand)]
enum Validate {
    /// Accuracy and convergence order of the SPH gradient and Laplacian models on Franke's
    /// function (2D) and sin 2x·cos 3y·eᶻ (3D), ordered and disordered particles.
    Operators(OperatorArgs),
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
            Some(ryushi::Error::InvalidInput { .. } | ryushi::Error::Io { .. }) => 2,
            _ => 1,
        };
        Failure { code, error }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("error: {:#}", f.error);
            ExitCode::from(f.code)
        }
    }
}

fn run(cli: Cli) -> Result<(), Failure> {
    if let Some(n) = cli.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n as usize)
            .build_global()
            .context("starting the thread pool")?;
    }
    match cli.command {
        Command::Validate(Validate::Operators(args)) => validate_operators(args),
    }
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
    std::fs::create_dir_all(&args.out)
        .map_err(|source| ryushi::Error::Io {
            path: args.out.clone(),
            source,
        })
        .context("creating the output folder")?;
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
