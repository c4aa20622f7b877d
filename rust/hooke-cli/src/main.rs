//! The `hooke` command: benchmarks, the paper's tables, studies.

mod accuracy;
mod bench;
mod error;
mod gpu;
mod methods;
mod npy;
mod paper;
mod plot;
mod projective;
mod render;
mod rss;
mod scenes;
mod stability;
mod timing;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "hooke", version, about = "Mass-spring simulation: benchmarks, the paper's tables, studies")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Time scenes × integrators × backends
    Bench(bench::BenchArgs),
    /// Rerun the paper's Table 1 or 3 here, beside the paper's numbers
    Paper(paper::PaperArgs),
    /// Work-precision: error against wall time and force evaluations per integrator and dt
    Accuracy(accuracy::AccuracyArgs),
    /// Largest stable dt per integrator (bisection) beside the bound from w_max
    Stability(stability::StabilityArgs),
    /// The methods table the apps read: each study's named methods, merged from accuracy.json files
    Methods(methods::MethodsArgs),
    /// Step a scene, then draw one frame offscreen into a PNG (needs a GPU adapter; lavapipe will do)
    Render(render::RenderArgs),
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Bench(a) => bench::run(a),
        Command::Paper(a) => paper::run(a),
        Command::Accuracy(a) => accuracy::run(a),
        Command::Stability(a) => stability::run(a),
        Command::Methods(a) => methods::run(a),
        Command::Render(a) => render::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            log::debug!("{e:?}");
            eprintln!("hooke: {e}");
            ExitCode::from(2)
        }
    }
}
