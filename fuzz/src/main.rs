//! The stable-toolchain fuzz runner: random FMI call sequences, each checked (see the
//! driver's documentation), from a fixed seed. CI runs a fixed number of sequences; give
//! `--seconds` for a long run. A failure prints the sequence's calls and the command that
//! replays it.

use clap::Parser;
use std::process::ExitCode;
use std::time::{Duration, Instant};
use wormgear_fuzz::{Config, Report, Table, function_names3, functions, run, run3, sequence_bytes};

#[derive(Parser)]
#[command(
    version,
    about = "Random FMI 2.0 or 3.0 call sequences through wormgear's C entry points"
)]
struct Args {
    /// The API to fuzz: 2 (FMI 2.0, the 44 fmi2* functions: 34 on a Co-Simulation instance,
    /// and Model Exchange's 10 with them on a Model Exchange one) or 3 (FMI 3.0, the 75 fmi3*).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(2..=3))]
    api: u8,
    /// The interface of the fuzzed instance, `cs` or `me` (Model Exchange).
    #[arg(long, default_value = "cs", value_parser = ["cs", "me"])]
    interface: String,
    /// Seed of the sequences (the same seed gives the same calls on every machine).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Number of sequences (0: until --seconds have passed).
    #[arg(long, default_value_t = 2000)]
    sequences: u64,
    /// Stop after this many seconds of wall time (0: no limit).
    #[arg(long, default_value_t = 0.0)]
    seconds: f64,
    /// Calls per sequence, at most.
    #[arg(long, default_value_t = 60)]
    calls: usize,
    /// CPU time one call may take, in milliseconds (fmi2DoStep: plus 500 µs per period of
    /// motion in its interval, scaled alike).
    #[arg(long, default_value_t = 2000)]
    budget_ms: u64,
    /// Run only this sequence, printing every call.
    #[arg(long)]
    replay: Option<u64>,
    /// Bytes of input per sequence.
    #[arg(long, default_value_t = 8192)]
    bytes: usize,
}

impl Args {
    /// The state table of the API and interface asked for.
    fn table(&self) -> Table {
        match (self.api, self.interface == "me") {
            (3, true) => Table::fmi3_me(),
            (3, false) => Table::fmi3(),
            (_, true) => Table::fmi2_me(),
            _ => Table::load(),
        }
    }

    /// The CPU budgets, scaled by --budget-ms.
    fn config(&self) -> Config {
        Config {
            max_calls: self.calls,
            call_budget: Duration::from_millis(self.budget_ms),
            per_period_budget: Config::default()
                .per_period_budget
                .mul_f64(self.budget_ms as f64 / 2000.0),
            trace: self.replay.is_some(),
        }
    }
}

/// What the sequences run so far add up to.
struct Totals {
    sequences: u64,
    calls: u64,
    probes: u64,
    /// Per function, the calls by status.
    statuses: Vec<[u64; 5]>,
    slowest: (Duration, String),
}

impl Totals {
    fn add(&mut self, report: &Report) {
        self.sequences += 1;
        self.calls += report.calls;
        self.probes += report.probe_calls;
        for (total, s) in self.statuses.iter_mut().zip(&report.statuses) {
            total.iter_mut().zip(s).for_each(|(t, n)| *t += n);
        }
        if report.slowest > self.slowest.0 {
            self.slowest = (report.slowest, report.slowest_call.clone());
        }
    }

    /// The table of statuses per function, the slowest call and the totals.
    fn print(&self, names: &[String], started: Instant) {
        println!(
            "{:<28} {:>9} {:>9} {:>9} {:>9}",
            "function", "OK", "Warning", "Discard", "Error"
        );
        for (name, s) in names.iter().zip(&self.statuses) {
            println!("{name:<28} {:>9} {:>9} {:>9} {:>9}", s[0], s[1], s[2], s[3]);
        }
        println!(
            "slowest call: {:.3} s CPU, {}",
            self.slowest.0.as_secs_f64(),
            self.slowest.1
        );
        println!(
            "{} sequences, {} calls (and {} calls observing the instance) in {:.1} s: no failure",
            self.sequences,
            self.calls,
            self.probes,
            started.elapsed().as_secs_f64()
        );
    }
}

fn main() -> ExitCode {
    let args = Args::parse();
    let me = args.interface == "me";
    let table = args.table();
    let names: Vec<String> = if args.api == 3 {
        function_names3(&table)
    } else {
        functions(me).iter().map(ToString::to_string).collect()
    };
    let config = args.config();
    println!(
        "fmi-fuzz {} on wormgear {} (FMI {}.0): seed {}, at most {} calls per sequence, {} ms CPU per call",
        env!("CARGO_PKG_VERSION"),
        wormgear::fmu::xml::guid(),
        args.api,
        args.seed,
        args.calls,
        args.budget_ms
    );
    let started = Instant::now();
    let range: Box<dyn Iterator<Item = u64>> = match args.replay {
        Some(k) => Box::new(k..=k),
        None if args.sequences == 0 => Box::new(0..),
        None => Box::new(0..args.sequences),
    };
    let mut totals = Totals {
        sequences: 0,
        calls: 0,
        probes: 0,
        statuses: vec![[0u64; 5]; names.len()],
        slowest: (Duration::ZERO, String::new()),
    };
    let mut last_progress = Instant::now();
    for k in range {
        if args.seconds > 0.0 && started.elapsed().as_secs_f64() >= args.seconds {
            break;
        }
        let bytes = sequence_bytes(args.seed, k, args.bytes);
        let report = if args.api == 3 {
            run3(&bytes, &config, &table, me)
        } else {
            run(&bytes, &config, &table, me)
        };
        totals.add(&report);
        if let Some(failure) = report.failure {
            eprintln!("FAILED in sequence {k}: {failure}\ncalls of the sequence:");
            for line in &report.trace {
                eprintln!("  {line}");
            }
            eprintln!(
                "replay: cargo run --release -p wormgear-fuzz -- --api {} --interface {} --seed {} --replay {k}",
                args.api, args.interface, args.seed
            );
            return ExitCode::FAILURE;
        }
        if last_progress.elapsed() >= Duration::from_secs(30) {
            eprintln!(
                "  {} sequences, {} calls, {:.0} s",
                totals.sequences,
                totals.calls,
                started.elapsed().as_secs_f64()
            );
            last_progress = Instant::now();
        }
    }
    totals.print(&names, started);
    ExitCode::SUCCESS
}
