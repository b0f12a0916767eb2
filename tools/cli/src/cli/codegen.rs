//! `parakin codegen`: print the generated source, or the operation count of each kernel.

use super::shared::{CliError, SpecArg};

/// Arguments of `parakin codegen`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    spec: SpecArg,
    /// Print each kernel's operation count after CSE and the generation time instead of
    /// the source.
    #[arg(long)]
    counts: bool,
}

/// Runs the command.
pub fn run(args: &Args) -> Result<(), CliError> {
    let (text, name) = args.spec.source()?;
    let start = std::time::Instant::now();
    let mechanism = parakin_model::parse(&text, &name)?;
    let module = parakin_codegen::emit::generate(&mechanism, &text, &name)
        .map_err(|e| CliError::Message(e.to_string()))?;
    let elapsed = start.elapsed();
    if args.counts {
        println!(
            "{:<40} {:>8} {:>8} {:>8} {:>6} {:>6} {:>6}",
            "kernel", "total", "add/sub", "mul", "div", "neg", "fn"
        );
        for (kernel, c) in &module.operation_counts {
            println!(
                "{kernel:<40} {:>8} {:>8} {:>8} {:>6} {:>6} {:>6}",
                c.total(),
                c.additions,
                c.multiplications,
                c.divisions,
                c.negations,
                c.functions
            );
        }
        println!(
            "spec → formatted source: {:.3} s ({} bytes, {} lines)",
            elapsed.as_secs_f64(),
            module.source.len(),
            module.source.lines().count()
        );
    } else {
        print!("{}", module.source);
    }
    Ok(())
}
