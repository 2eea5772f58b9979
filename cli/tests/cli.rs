//! The `wormgear` binary: errors and the documented output files.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn wormgear(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wormgear"))
        .args(args)
        .output()
        .expect("runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wormgear-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn csv(path: &Path) -> (String, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    (
        header,
        lines.map(|l| l.split(',').map(str::to_string).collect()).collect(),
    )
}

#[test]
fn unknown_parameters_and_bad_values_are_clear_errors() {
    let o = wormgear(&["params", "--set", "worm_mas=1.2"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("unknown parameter `worm_mas`") && e.contains("worm_mass") && e.contains("backlash"),
        "{e}"
    );
    let o = wormgear(&["params", "--set", "worm_mass=-1"]);
    assert!(!o.status.success() && stderr(&o).contains("worm_mass") && stderr(&o).contains("> 0"));
    let o = wormgear(&["params", "--set", "worm_mass=heavy"]);
    assert!(!o.status.success() && stderr(&o).contains("not a number"));
    let o = wormgear(&["params", "--set", "worm_mass"]);
    assert!(!o.status.success() && stderr(&o).contains("name=value"));
    let dir = tmp("toml");
    let file = dir.join("p.toml");
    std::fs::write(&file, "mesh_damping_ratio = 1.2\nwheel_teth = 37\n").unwrap();
    let o = wormgear(&["params", "--params", file.to_str().unwrap()]);
    assert!(!o.status.success() && stderr(&o).contains("wheel_teth") && stderr(&o).contains("wheel_teeth"));
    std::fs::write(&file, "mesh_damping_ratio = 1.2\nformulation = \"seed-literal\"\n").unwrap();
    let o = wormgear(&["params", "--params", file.to_str().unwrap(), "--set", "backlash=2e-4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    let row = |name: &str| {
        out.lines()
            .find(|l| l.starts_with(&format!("{name} ")))
            .unwrap()
            .to_string()
    };
    assert!(
        row("mesh_damping_ratio").split_whitespace().nth(3) == Some("1.2"),
        "{}",
        row("mesh_damping_ratio")
    );
    assert!(row("backlash").split_whitespace().nth(3) == Some("0.0002"));
    assert!(row("formulation").contains("seed-literal"));
}

#[test]
fn params_lists_every_parameter_with_unit_and_default() {
    let o = wormgear(&["params"]);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    for p in wormgear::PARAMETERS {
        let line = out
            .lines()
            .find(|l| l.starts_with(&format!("{} ", p.name)))
            .expect(p.name);
        assert!(line.contains(p.unit) && line.contains(&p.default.to_string()), "{line}");
    }
}

#[test]
fn bad_ranges_are_rejected() {
    for r in ["2.5:0.1:10", "0.1:2.5", "0:1:10", "0.1:2.5:1", "a:b:c", "0.1:2.5:-3"] {
        let o = wormgear(&["bifurcation", "--omega", r]);
        assert!(!o.status.success(), "{r}");
        assert!(stderr(&o).contains("MIN:MAX:POINTS"), "{r}: {}", stderr(&o));
    }
    let o = wormgear(&["simulate", "--omega", "-1"]);
    assert!(!o.status.success() && stderr(&o).contains("--omega"));
}

const SUMMARY_HEADER: &str = "omega,branch,start,status,motion,period,impacts_per_period,xn_min,xn_max,lyapunov,lyapunov_err,transient_periods,record_periods,worm_rpm,mesh_hz";

#[test]
fn a_small_sweep_writes_the_documented_files() {
    let dir = tmp("sweep");
    let o = wormgear(&[
        "bifurcation",
        "--omega",
        "0.5:1.4:4",
        "--both-directions",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    for f in ["points.csv", "summary.csv", "bifurcation.png", "bifurcations.txt"] {
        assert!(
            stdout.contains(&format!("wrote {}", dir.join(f).display())),
            "{f} not reported:\n{stdout}"
        );
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 0);
    }
    // Without the seed preset or --compare-seed there is no seed table.
    assert!(!stdout.contains("seed") && !stdout.contains("0.5089"), "{stdout}");
    assert!(stdout.contains("Points: 8 ok, 0 unsettled, 0 failed"), "{stdout}");
    let (h, rows) = csv(&dir.join("summary.csv"));
    assert_eq!(h, SUMMARY_HEADER);
    assert_eq!(rows.len(), 8);
    let (_, pts) = csv(&dir.join("points.csv"));
    let mut section_points = 0;
    for r in &rows {
        assert!(r[1] == "up" || r[1] == "down");
        assert_eq!(r[3], "ok");
        let period: u32 = r[5].parse().unwrap();
        assert!((1..=16).contains(&period), "{r:?}");
        assert_eq!(r[4], format!("period-{period}"));
        let (lo, hi): (f64, f64) = (r[7].parse().unwrap(), r[8].parse().unwrap());
        assert!(lo <= hi);
        // A settled periodic point runs no Lyapunov twin: the column is empty.
        assert_eq!(r[9], "");
        let (transient, record): (u32, u32) = (r[11].parse().unwrap(), r[12].parse().unwrap());
        assert!(transient < 300 && (8..=64).contains(&record), "settled quickly: {r:?}");
        section_points += record;
    }
    // One section point per recorded period.
    assert_eq!(pts.len() as u32, section_points);
    // The first point of each branch starts from the static equilibrium, the others continue.
    let starts: Vec<&str> = rows.iter().map(|r| r[2].as_str()).collect();
    assert_eq!(
        starts,
        [
            "equilibrium",
            "continued",
            "continued",
            "continued",
            "continued",
            "continued",
            "continued",
            "equilibrium"
        ]
    );
    assert_eq!(&std::fs::read(dir.join("bifurcation.png")).unwrap()[1..4], b"PNG");
}

#[test]
fn the_seed_table_matches_only_within_the_sweep_and_marks_coarse_detections() {
    let dir = tmp("seedtable");
    let o = wormgear(&[
        "bifurcation",
        "--omega",
        "2.2:2.5:4",
        "--compare-seed",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    for kind in ["grazing", "jump", "period doubling", "chaos onset", "chaos end"] {
        let line = stdout
            .lines()
            .find(|l| l.trim_start().starts_with(kind) && l.contains("seed "))
            .unwrap_or_else(|| panic!("{kind}:\n{stdout}"));
        assert!(line.contains("outside the sweep's range"), "{line}");
    }
    // The seed preset turns the table on; a 5-point grid makes every detection coarse.
    let o = wormgear(&[
        "bifurcation",
        "--preset",
        "seed",
        "--omega",
        "0.4:0.7:5",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let grazing = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("grazing") && l.contains("seed "))
        .unwrap();
    assert!(grazing.contains("here 0.") && grazing.contains("± 0.0750"), "{grazing}");
    assert!(grazing.contains("(coarse)"), "{grazing}");
}

#[test]
fn the_seed_preset_loads_and_the_load_torque_is_balanced_when_only_the_input_is_given() {
    let o = wormgear(&["params", "--preset", "seed"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    let value = |name: &str| -> f64 {
        let line = out.lines().find(|l| l.starts_with(&format!("{name} "))).unwrap();
        line.split_whitespace().nth(3).unwrap().parse().unwrap()
    };
    assert_eq!(value("input_torque"), 50.0);
    assert!((value("load_torque") - 50.0 * 37.0 / 3.0).abs() < 1e-9);
    assert_eq!(value("worm_inertia"), 2.9e-3);
    assert_eq!(value("wheel_inertia"), 0.16);
    // Only the input torque given: the load torque follows, and a note says so.
    let o = wormgear(&["params", "--set", "input_torque=120"]);
    assert!(o.status.success());
    assert!(stderr(&o).contains("load_torque = 1480") && stderr(&o).contains("static balance"));
    let out = String::from_utf8_lossy(&o.stdout);
    let line = out.lines().find(|l| l.starts_with("load_torque ")).unwrap();
    assert_eq!(line.split_whitespace().nth(3), Some("1480"), "{line}");
    // Both given: no balancing.
    let o = wormgear(&["params", "--set", "input_torque=120", "--set", "load_torque=1000"]);
    assert!(!stderr(&o).contains("static balance"));
    let o = wormgear(&["params", "--preset", "nope"]);
    assert!(!o.status.success() && stderr(&o).contains("unknown preset `nope`") && stderr(&o).contains("seed"));
}

#[test]
fn a_sweep_survives_failed_points_reports_them_and_exits_with_3() {
    let dir = tmp("failed");
    // The seed-literal rows diverge at every ω: every point fails, the sweep still finishes.
    let o = wormgear(&[
        "bifurcation",
        "--set",
        "formulation=seed-literal",
        "--omega",
        "0.5:1.5:3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("3 points failed"), "{e}");
    assert!(e.contains("continues from the static equilibrium"), "{e}");
    let (_, rows) = csv(&dir.join("summary.csv"));
    assert_eq!(rows.len(), 3);
    for r in &rows {
        assert_eq!(r[3], "failed: diverged", "{r:?}");
        assert_eq!(r[2], "equilibrium");
    }
    assert!(String::from_utf8_lossy(&o.stdout).contains("Points: 0 ok, 0 unsettled, 3 failed"));
}

#[test]
fn sweeps_are_bit_identical_on_any_number_of_threads() {
    // The seed preset over a range with period doubling and hysteresis, both directions.
    let run = |threads: &str| {
        let dir = tmp(&format!("threads{threads}"));
        let o = Command::new(env!("CARGO_BIN_EXE_wormgear"))
            .args([
                "bifurcation",
                "--preset",
                "seed",
                "--omega",
                "0.8:1.0:12",
                "--both-directions",
                "--out",
            ])
            .arg(&dir)
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        (
            std::fs::read(dir.join("summary.csv")).unwrap(),
            std::fs::read(dir.join("points.csv")).unwrap(),
        )
    };
    let one = run("1");
    assert_eq!(one, run("2"), "2 threads differ from 1");
    assert_eq!(one, run("8"), "8 threads differ from 1");
    let text = String::from_utf8_lossy(&one.0);
    assert!(
        text.contains("period-2") && text.contains("period-1"),
        "the range is not trivial:\n{text}"
    );
}

#[test]
fn simulate_writes_time_series_events_and_plots() {
    let dir = tmp("sim");
    let o = wormgear(&[
        "simulate",
        "--omega",
        "1.2",
        "--periods",
        "5",
        "--transient",
        "50",
        "--samples",
        "16",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = csv(&dir.join("timeseries.csv"));
    let cols: Vec<&str> = h.split(',').collect();
    assert_eq!(cols.len(), 1 + 16 + 4 + 3 + 6);
    assert_eq!(cols[0], "tau");
    assert_eq!(
        &cols[17..24],
        &["xn", "xn_dot", "P", "contact", "t_s", "mesh_force_N", "dynamic_factor"]
    );
    assert_eq!(cols[24], "support_force_x1_N");
    assert_eq!(rows.len(), 5 * 16 + 1);
    assert!(rows.iter().all(|r| ["-1", "0", "1"].contains(&r[20].as_str())));
    // The SI columns against the dimensionless ones: t = tau / omega_n, Fm = P M1 omega_n^2 b_c,
    // the dynamic factor Fm over the static force Tg / (a1 R1) of the balanced defaults.
    let p = wormgear::Params::default();
    let g = p.groups().unwrap();
    for r in &rows {
        let f = |k: usize| r[k].parse::<f64>().unwrap();
        assert!((f(21) - f(0) / g.omega_n).abs() <= 1e-12 * f(21).abs().max(1e-12));
        assert!((f(22) - f(19) * g.force_scale).abs() <= 1e-9 * f(22).abs().max(1.0));
        let static_force = p.input_torque / (g.a1 * g.r1);
        assert!((f(23) - f(22) / static_force).abs() <= 1e-9 * f(23).abs().max(1e-3));
    }
    let (h, rows) = csv(&dir.join("events.csv"));
    assert_eq!(h, "tau,surface,direction,kind");
    assert!(
        rows.iter()
            .any(|r| r[3] == "impact-drive" && r[1] == "mesh+b" && r[2] == "rising")
    );
    for f in ["phase.png", "poincare.png", "time.png"] {
        assert_eq!(&std::fs::read(dir.join(f)).unwrap()[1..4], b"PNG", "{f}");
    }
}

#[test]
fn the_damping_study_writes_three_diagrams_and_a_summary() {
    let dir = tmp("damping");
    let o = wormgear(&[
        "damping-study",
        "--points",
        "3",
        "--transient",
        "20",
        "--record",
        "6",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = csv(&dir.join("damping_summary.csv"));
    assert_eq!(
        h,
        "xi_p,chaotic_points,chaotic_intervals,grazing_omega,unsettled,failed"
    );
    assert_eq!(
        rows.iter().map(|r| r[0].as_str()).collect::<Vec<_>>(),
        vec!["0.08", "1", "1.2"]
    );
    for xi in ["0.08", "1", "1.2"] {
        assert!(dir.join(format!("xi_{xi}")).join("summary.csv").exists());
    }
    assert!(String::from_utf8_lossy(&o.stdout).contains("xi_p = 1.2:"));
    assert_eq!(&std::fs::read(dir.join("damping_study.png")).unwrap()[1..4], b"PNG");
}

fn run_toml(dir: &Path) -> toml::Table {
    std::fs::read_to_string(dir.join("run.toml")).unwrap().parse().unwrap()
}

#[test]
fn every_run_records_what_produced_it_and_the_record_loads_back() {
    let dir = tmp("provenance");
    let o = wormgear(&[
        "simulate",
        "--omega",
        "0.9",
        "--xi-p",
        "1.0",
        "--set",
        "mesh_stiffness_fluctuation=0.3",
        "--transient",
        "20",
        "--periods",
        "5",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("run.toml"));
    let t = run_toml(&dir);
    assert_eq!(t["mesh_damping_ratio"].as_float(), Some(1.0), "--xi-p on simulate");
    assert_eq!(t["mesh_stiffness_fluctuation"].as_float(), Some(0.3));
    let run = t["run"].as_table().unwrap();
    assert_eq!(run["status"].as_str(), Some("complete"));
    assert_eq!(run["version"].as_str(), Some(env!("CARGO_PKG_VERSION")));
    assert!(run["commit"].as_str().unwrap().len() >= 7);
    assert!(run["command"].as_str().unwrap().contains("simulate --omega 0.9"));
    assert!(run["seconds"].as_float().unwrap() >= 0.0);
    assert_eq!(run["rtol"].as_float(), Some(1e-8));
    assert_eq!(run["omega"].as_float(), Some(0.9));
    // The record loads with --params and gives the same parameters.
    let again = wormgear(&["params", "--toml", "--params", dir.join("run.toml").to_str().unwrap()]);
    assert!(again.status.success(), "{}", stderr(&again));
    let reloaded: toml::Table = String::from_utf8_lossy(&again.stdout).parse().unwrap();
    for (k, v) in &reloaded {
        assert_eq!(Some(v), t.get(k), "{k}");
    }
}

#[test]
fn params_toml_round_trips_through_params() {
    let dir = tmp("params-toml");
    let o = wormgear(&[
        "params",
        "--toml",
        "--set",
        "backlash=2e-4",
        "--set",
        "formulation=seed-literal",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let file = dir.join("p.toml");
    std::fs::write(&file, &o.stdout).unwrap();
    let back = wormgear(&["params", "--toml", "--params", file.to_str().unwrap()]);
    assert_eq!(
        back.stdout, o.stdout,
        "a written parameter file loads to the same parameters"
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("backlash = 0.0002"));
}

#[test]
fn a_bad_output_directory_fails_before_any_work_and_a_refused_run_leaves_nothing() {
    let dir = tmp("bad-out");
    let file = dir.join("afile");
    std::fs::write(&file, "x").unwrap();
    let o = wormgear(&[
        "bifurcation",
        "--omega",
        "0.5:1.8:400",
        "--out",
        file.join("sub").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("cannot create the output directory"),
        "{}",
        stderr(&o)
    );
    // Refused arguments create no directory.
    let empty = dir.join("never");
    let o = wormgear(&["damping-study", "--points", "0", "--out", empty.to_str().unwrap()]);
    assert!(!o.status.success() && stderr(&o).contains("--points"), "{}", stderr(&o));
    assert!(!empty.exists(), "a refused run left a directory behind");
}

#[test]
fn the_cli_takes_negative_values_suggests_names_and_explains_matlab_ranges() {
    let o = wormgear(&["simulate", "--omega", "-1"]);
    assert!(stderr(&o).contains("--omega -1 must be > 0"), "{}", stderr(&o));
    let o = wormgear(&["simulate", "--omega", "1", "--set", "mesh_dampng_ratio=1"]);
    assert!(
        stderr(&o).contains("did you mean `mesh_damping_ratio`"),
        "{}",
        stderr(&o)
    );
    let o = wormgear(&["bifurcation", "--omega", "0.5:1:2"]);
    assert!(
        stderr(&o).contains("MIN:STEP:MAX") && stderr(&o).contains("0.5:1.5:2"),
        "{}",
        stderr(&o)
    );
    let o = wormgear(&["bifurcation", "--omega", "0.1:0.01:2.5"]);
    assert!(
        stderr(&o).contains("0.1:2.5") && stderr(&o).contains(":241"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn every_flag_has_help_and_none_is_offered_where_it_does_nothing() {
    for cmd in [
        "params",
        "simulate",
        "bifurcation",
        "damping-study",
        "map",
        "continue",
        "completions",
        "man",
    ] {
        let o = wormgear(&[cmd, "--help"]);
        let text = String::from_utf8_lossy(&o.stdout).to_string();
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let t = line.trim_start();
            if t.starts_with("--") || (t.starts_with('-') && t.chars().nth(2) == Some(',')) {
                // The help text is on the same line or the next (clap wraps long ones).
                let same = t.split_whitespace().count() > 2 || t.contains("  ");
                let next = lines
                    .get(i + 1)
                    .is_some_and(|n| n.starts_with("          ") && !n.trim().is_empty());
                assert!(same || next, "{cmd}: `{t}` has no help text");
            }
        }
        if cmd == "params" {
            for flag in ["--out", "--rtol", "--atol", "--method"] {
                assert!(!text.contains(flag), "params offers {flag}, which does nothing there");
            }
        }
    }
}

#[test]
fn completions_and_the_man_page_are_generated() {
    for shell in ["bash", "zsh", "fish"] {
        let o = wormgear(&["completions", shell]);
        assert!(
            o.status.success() && String::from_utf8_lossy(&o.stdout).contains("bifurcation"),
            "{shell}"
        );
    }
    let o = wormgear(&["man"]);
    let man = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && man.contains(".TH") && man.contains("wormgear"));
}

#[test]
fn operating_points_and_sweeps_can_be_given_in_rpm_or_hz() {
    // omega = z1 n / omega_n: the defaults' omega_n = sqrt(Km / M1), z1 = 3.
    let p = wormgear::Params::default();
    let wn = p.omega_n();
    let rpm_of = |omega: f64| omega * wn / 3.0 * 60.0 / std::f64::consts::TAU;
    let dir = tmp("rpm");
    let rpm = rpm_of(1.2);
    let o = wormgear(&[
        "simulate",
        "--worm-rpm",
        &rpm.to_string(),
        "--transient",
        "20",
        "--periods",
        "3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let run = run_toml(&dir);
    let omega = run["run"]["omega"].as_float().unwrap();
    assert!((omega - 1.2).abs() < 1e-12, "{omega}");
    assert!(stderr(&o).contains("omega = 1.200000"), "{}", stderr(&o));
    // Without any operating point, the parameters' worm_speed is used (not overridden).
    let dir = tmp("speed");
    let o = wormgear(&[
        "simulate",
        "--set",
        "worm_speed=10000",
        "--transient",
        "20",
        "--periods",
        "3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let omega = run_toml(&dir)["run"]["omega"].as_float().unwrap();
    assert!((omega - 3.0 * 10000.0 / wn).abs() < 1e-12, "{omega}");
    // A sweep in Hz: the summary carries omega, rpm and Hz for every point.
    let dir = tmp("hz");
    let hz = |omega: f64| omega * wn / std::f64::consts::TAU;
    let range = format!("{}:{}:3", hz(0.5), hz(0.7));
    let o = wormgear(&[
        "bifurcation",
        "--mesh-hz",
        &range,
        "--transient",
        "20",
        "--record",
        "6",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = csv(&dir.join("summary.csv"));
    let cols: Vec<&str> = h.split(',').collect();
    let at = |name: &str| cols.iter().position(|c| *c == name).unwrap();
    for (r, want) in rows.iter().zip([0.5, 0.6, 0.7]) {
        let omega: f64 = r[at("omega")].parse().unwrap();
        assert!((omega - want).abs() < 1e-12, "{omega}");
        let mesh: f64 = r[at("mesh_hz")].parse().unwrap();
        assert!((mesh - hz(want)).abs() < 1e-9 * hz(want));
        let worm: f64 = r[at("worm_rpm")].parse().unwrap();
        assert!((worm - rpm_of(want)).abs() < 1e-9 * rpm_of(want));
    }
    // Two units at once are refused.
    let o = wormgear(&["simulate", "--omega", "1", "--worm-rpm", "1000"]);
    assert!(
        !o.status.success() && stderr(&o).contains("cannot be used with"),
        "{}",
        stderr(&o)
    );
}

/// Complete lines (ending in a newline) of a file that a running command appends to; 0
/// while it does not exist.
fn complete_lines(path: &Path) -> usize {
    std::fs::read(path).map_or(0, |b| b.iter().filter(|c| **c == b'\n').count())
}

/// A readiness test for [`interrupt`]: `n` finished points streamed to `summary` (a sweep's
/// summary.csv, whose first line is the header).
fn points_done(summary: PathBuf, n: usize) -> impl Fn() -> bool {
    move || complete_lines(&summary) > n
}

/// A readiness test for [`interrupt`]: `n` finished columns in a map's column log
/// (resume.toml, one `cINDEX = "..."` line per column).
fn columns_done(dir: &Path, n: usize) -> impl Fn() -> bool + '_ {
    move || {
        std::fs::read_to_string(dir.join("resume.toml"))
            .is_ok_and(|t| t.lines().filter(|l| l.starts_with('c') && l.ends_with('"')).count() >= n)
    }
}

/// Starts `wormgear args`, waits until `ready` holds (observable progress: it checks every
/// 20 ms for as long as the machine takes), then sends it SIGINT with kill(1) (a real signal
/// to a real child) and waits for it. A child that ends before it is ready fails the test.
fn interrupt(args: &[&str], ready: impl Fn() -> bool) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_wormgear"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("runs");
    while !ready() {
        if child.try_wait().expect("waits").is_some() {
            let o = child.wait_with_output().unwrap();
            panic!("{args:?} ended before it could be interrupted: {}", stderr(&o));
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success(), "kill -INT failed");
    let o = child.wait_with_output().unwrap();
    assert_ne!(
        o.status.code(),
        Some(0),
        "{args:?} finished before the interrupt arrived: give it more work"
    );
    o
}

#[test]
fn sigint_mid_sweep_keeps_the_complete_points_and_marks_the_run_interrupted() {
    let dir = tmp("sigint");
    let out = dir.to_str().unwrap();
    // Interrupted once a few points are done, with many more to go.
    let o = interrupt(
        &[LONG_SWEEP, &["--out", out]].concat(),
        points_done(dir.join("summary.csv"), 4),
    );
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted: the complete part"), "{}", stderr(&o));
    let run = run_toml(&dir);
    assert_eq!(run["run"]["status"].as_str(), Some("interrupted"));
    let (h, rows) = csv(&dir.join("summary.csv"));
    assert_eq!(h, SUMMARY_HEADER);
    assert!(
        (4..2 * LONG_SWEEP_POINTS).contains(&rows.len()),
        "the sweep was stopped part-way ({} rows)",
        rows.len()
    );
    // What is written is complete: every row is a finished point with its status.
    assert!(
        rows.iter()
            .all(|r| ["ok", "unsettled"].contains(&r[3].as_str()) || r[3].starts_with("failed"))
    );
}

#[test]
fn sigint_mid_simulate_writes_the_recorded_part() {
    let dir = tmp("sigint-sim");
    let out = dir.to_str().unwrap();
    let o = interrupt(
        &[
            "simulate",
            "--omega",
            "1.2",
            "--transient",
            "100",
            "--periods",
            "200000",
            "--samples",
            "8",
            "--out",
            out,
        ],
        || std::fs::metadata(dir.join("timeseries.csv")).is_ok_and(|m| m.len() > 0),
    );
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert_eq!(run_toml(&dir)["run"]["status"].as_str(), Some("interrupted"));
    let (_, rows) = csv(&dir.join("timeseries.csv"));
    assert!(!rows.is_empty() && rows.len() < 200_000 * 8, "{} rows", rows.len());
    assert!(rows.iter().all(|r| r.len() == 30), "no torn row");
}

#[test]
fn the_damping_study_takes_its_values_and_range() {
    let dir = tmp("damping-values");
    let o = wormgear(&[
        "damping-study",
        "--values",
        "0.2,0.5",
        "--omega",
        "0.6:0.9",
        "--points",
        "3",
        "--transient",
        "20",
        "--record",
        "6",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (_, rows) = csv(&dir.join("damping_summary.csv"));
    assert_eq!(
        rows.iter().map(|r| r[0].as_str()).collect::<Vec<_>>(),
        vec!["0.2", "0.5"]
    );
    let (h, rows) = csv(&dir.join("xi_0.5").join("summary.csv"));
    let at = h.split(',').position(|c| c == "omega").unwrap();
    let omegas: Vec<f64> = rows.iter().map(|r| r[at].parse().unwrap()).collect();
    assert!(
        omegas.iter().all(|w| (0.6..=0.9).contains(w)) && omegas.len() == 6,
        "{omegas:?}"
    );
    let run = run_toml(&dir);
    assert_eq!(run["run"]["xi_p_values"].as_array().unwrap().len(), 2);
    for bad in [["--values", "-1"], ["--omega", "0.9:0.6"]] {
        let o = wormgear(&[
            "damping-study",
            bad[0],
            bad[1],
            "--out",
            dir.join("bad").to_str().unwrap(),
        ]);
        assert!(!o.status.success() && stderr(&o).contains(bad[0]), "{}", stderr(&o));
    }
}

#[test]
fn any_parameter_can_be_swept_at_a_fixed_operating_point() {
    // The stiffness fluctuation ka swept at omega = 1.2 both ways: the same files, the
    // parameter as the first column and the fixed omega beside it.
    let dir = tmp("param-sweep");
    let o = wormgear(&[
        "bifurcation",
        "--sweep",
        "mesh_stiffness_fluctuation=0:0.4:5",
        "--omega",
        "1.2",
        "--both-directions",
        "--transient",
        "40",
        "--record",
        "16",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = csv(&dir.join("summary.csv"));
    let cols: Vec<&str> = h.split(',').collect();
    assert_eq!(cols[0], "mesh_stiffness_fluctuation");
    assert_eq!(&cols[cols.len() - 3..], &["omega", "worm_rpm", "mesh_hz"]);
    assert_eq!(rows.len(), 10, "5 values x 2 branches");
    let values: Vec<f64> = rows
        .iter()
        .filter(|r| r[1] == "up")
        .map(|r| r[0].parse().unwrap())
        .collect();
    assert_eq!(values, vec![0.0, 0.1, 0.2, 0.30000000000000004, 0.4]);
    assert!(rows.iter().all(|r| r[cols.len() - 3] == "1.2"));
    // Each point is the ω-sweep's point for that parameter value: the first, from the static
    // equilibrium at ka = 0, is the same as an omega sweep's first point with ka = 0.
    let single = tmp("param-sweep-ref");
    let o2 = wormgear(&[
        "bifurcation",
        "--omega",
        "1.2:1.3:3",
        "--set",
        "mesh_stiffness_fluctuation=0",
        "--transient",
        "40",
        "--record",
        "16",
        "--out",
        single.to_str().unwrap(),
    ]);
    assert!(o2.status.success(), "{}", stderr(&o2));
    let (_, reference) = csv(&single.join("summary.csv"));
    assert_eq!(
        rows[0][2..13],
        reference[0][2..13],
        "the ka = 0 point equals the omega sweep's"
    );
    assert!(dir.join("bifurcation.png").exists() && dir.join("bifurcations.txt").exists());
    let table = std::fs::read_to_string(dir.join("bifurcations.txt")).unwrap();
    assert!(table.contains("mesh_stiffness_fluctuation"), "{table}");
}

#[test]
fn a_parameter_sweep_is_refused_before_any_work_for_an_unknown_name_or_a_value_out_of_range() {
    let o = wormgear(&[
        "bifurcation",
        "--sweep",
        "mesh_stifness_fluctuation=0:0.4:5",
        "--omega",
        "1.2",
    ]);
    assert!(
        stderr(&o).contains("did you mean `mesh_stiffness_fluctuation`"),
        "{}",
        stderr(&o)
    );
    let o = wormgear(&[
        "bifurcation",
        "--sweep",
        "mesh_stiffness_fluctuation=0:1.5:5",
        "--omega",
        "1.2",
    ]);
    assert!(
        !o.status.success() && stderr(&o).contains("mesh_stiffness_fluctuation"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn figures_come_as_png_and_svg_with_the_diagram_panels_and_a_truthful_legend() {
    let dir = tmp("figures");
    let markers = dir.join("markers.csv");
    std::fs::write(&markers, "label,omega\nmy reference,0.65\n").unwrap();
    let o = wormgear(&[
        "bifurcation",
        "--omega",
        "0.5:0.8:4",
        "--transient",
        "30",
        "--record",
        "8",
        "--markers",
        markers.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(&std::fs::read(dir.join("bifurcation.png")).unwrap()[1..4], b"PNG");
    let svg = std::fs::read_to_string(dir.join("bifurcation.svg")).unwrap();
    assert!(svg.starts_with("<svg"));
    for text in [
        "largest Lyapunov exp.",
        "impacts / period",
        "xn = +b (contact)",
        "up xn min/max",
        "my reference 0.65",
    ] {
        assert!(svg.contains(text), "the diagram lacks `{text}`");
    }
    // The legend names only the regimes present: the low-speed points are period-1 or 2.
    let (h, rows) = csv(&dir.join("summary.csv"));
    let motion = h.split(',').position(|c| c == "motion").unwrap();
    for (label, motion_name) in [("chaotic", "chaotic"), ("quasi-periodic", "quasi-periodic")] {
        let present = rows.iter().any(|r| r[motion] == motion_name);
        assert_eq!(svg.contains(&format!(">\n{label}\n<")), present, "{label}");
    }
    assert!(!svg.contains(">\n-0\n<") && !svg.contains(">\n-0.0\n<"), "a -0 tick");
    let sim = tmp("figures-sim");
    let o = wormgear(&[
        "simulate",
        "--omega",
        "1.2",
        "--transient",
        "20",
        "--periods",
        "4",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["phase", "poincare", "time"] {
        assert!(
            std::fs::read_to_string(sim.join(format!("{f}.svg")))
                .unwrap()
                .starts_with("<svg"),
            "{f}"
        );
    }
}

#[test]
fn section_only_records_one_row_per_period_and_nothing_else_grows() {
    let dir = tmp("section-only");
    let o = wormgear(&[
        "simulate",
        "--omega",
        "0.95",
        "--preset",
        "seed",
        "--periods",
        "50",
        "--section-only",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (h, rows) = csv(&dir.join("section.csv"));
    assert!(h.starts_with("tau,x1"));
    assert_eq!(rows.len(), 51, "one row per forcing period and the record's start");
    // The rows are one forcing period apart: the section.
    let tau: Vec<f64> = rows.iter().map(|r| r[0].parse().unwrap()).collect();
    let period = std::f64::consts::TAU / 0.95;
    assert!(tau.windows(2).all(|w| ((w[1] - w[0]) / period - 1.0).abs() < 1e-9));
    for absent in ["timeseries.csv", "events.csv", "phase.png", "time.png"] {
        assert!(!dir.join(absent).exists(), "{absent} written with --section-only");
    }
    assert!(dir.join("poincare.png").exists() && dir.join("poincare.svg").exists());
    assert_eq!(run_toml(&dir)["run"]["section_only"].as_bool(), Some(true));
    // The seed preset's omega = 0.95 is period 2 with the section alone too.
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("period-2"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    // Without it, a request whose series cannot fit is refused and --section-only offered.
    let o = wormgear(&[
        "simulate",
        "--omega",
        "1.2",
        "--periods",
        "2000000",
        "--out",
        dir.join("big").to_str().unwrap(),
    ]);
    assert!(stderr(&o).contains("--section-only"), "{}", stderr(&o));
}

#[test]
fn a_running_sweep_streams_its_finished_points() {
    let dir = tmp("stream");
    let seen_running = std::cell::Cell::new(false);
    let o = interrupt(&[LONG_SWEEP, &["--out", dir.to_str().unwrap()]].concat(), || {
        // Rows appear in summary.csv while run.toml still says `running`.
        let rows = std::fs::read_to_string(dir.join("summary.csv")).map_or(0, |t| t.lines().count());
        let running = std::fs::read_to_string(dir.join("run.toml")).is_ok_and(|t| t.contains("status = \"running\""));
        if rows > 3 && running {
            seen_running.set(true);
        }
        seen_running.get()
    });
    assert!(seen_running.get(), "no point was streamed while the sweep ran");
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    // At the end the files are complete and sorted (branch, then omega).
    let (_, rows) = csv(&dir.join("summary.csv"));
    let key: Vec<(String, f64)> = rows.iter().map(|r| (r[1].clone(), r[0].parse().unwrap())).collect();
    let mut sorted = key.clone();
    sorted.sort_by(|a, b| (a.0 != "up").cmp(&(b.0 != "up")).then(a.1.total_cmp(&b.1)));
    assert_eq!(key, sorted);
}

#[test]
fn simulate_and_sweeps_show_progress_on_a_terminal_only() {
    // script(1) gives the child a pseudo-terminal; without one nothing is drawn.
    assert!(
        Command::new("script").arg("--version").output().is_ok(),
        "script(1) (util-linux) is needed for this test"
    );
    let dir = tmp("tty");
    let exe = env!("CARGO_BIN_EXE_wormgear");
    let cmd = format!("{exe} simulate --omega 1.2 --periods 2000 --out {}", dir.display());
    let o = Command::new("script")
        .args(["-qec", &cmd, "/dev/null"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let tty = String::from_utf8_lossy(&o.stdout);
    assert!(tty.contains("forcing periods"), "no progress on a terminal: {tty}");
    let plain = wormgear(&[
        "simulate",
        "--omega",
        "1.2",
        "--periods",
        "20",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        !stderr(&plain).contains("forcing periods"),
        "progress drawn without a terminal"
    );
    let o = wormgear(&[
        "bifurcation",
        "--omega",
        "0.5:0.6:3",
        "--transient",
        "20",
        "--record",
        "6",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        stderr(&o).contains("rpm") && stderr(&o).contains("Hz"),
        "the omega sweep says its speeds: {}",
        stderr(&o)
    );
}

/// What an interrupted run is interrupted after: this many finished points streamed to the
/// summary.csv at this path in its directory, or this many finished map columns.
#[derive(Clone, Copy)]
enum After {
    Points(&'static str, usize),
    Columns(usize),
}

/// Runs `args` to the end in one directory, and in another interrupted by a real SIGINT
/// once it has finished what `after` says, then resumed with `resume`; returns both
/// directories.
fn run_interrupted_and_resumed(name: &str, args: &[&str], resume: &str, after: After) -> (PathBuf, PathBuf) {
    let whole = tmp(&format!("{name}-whole"));
    let o = wormgear(&[args, &["--out", whole.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let part = tmp(&format!("{name}-part"));
    let args = [args, &["--out", part.to_str().unwrap()]].concat();
    let o = match after {
        After::Points(file, n) => interrupt(&args, points_done(part.join(file), n)),
        After::Columns(n) => interrupt(&args, columns_done(&part, n)),
    };
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--resume"),
        "the message says how to continue: {}",
        stderr(&o)
    );
    assert!(part.join("resume.toml").exists());
    let o = wormgear(&[resume, "--resume", part.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    (whole, part)
}

fn assert_same_files(whole: &Path, part: &Path, files: &[&str]) {
    for f in files {
        assert_eq!(
            std::fs::read(whole.join(f)).unwrap(),
            std::fs::read(part.join(f)).unwrap(),
            "{f} differs from the uninterrupted run's"
        );
    }
}

/// The points of each branch of [`LONG_SWEEP`].
const LONG_SWEEP_POINTS: usize = 120;

/// A two-way sweep of a few seconds: many points of a fixed length, so that an interrupt
/// after the first few lands part-way on any machine.
const LONG_SWEEP: &[&str] = &[
    "bifurcation",
    "--omega",
    "0.3:2.4:120",
    "--both-directions",
    "--settling",
    "fixed",
    "--transient",
    "300",
    "--record",
    "100",
];

const SWEEP_FILES: &[&str] = &[
    "summary.csv",
    "points.csv",
    "bifurcations.txt",
    "bifurcation.png",
    "bifurcation.svg",
];

#[test]
fn resume_continues_an_interrupted_sweep_to_the_files_of_an_uninterrupted_run() {
    let (whole, part) =
        run_interrupted_and_resumed("resume", LONG_SWEEP, "bifurcation", After::Points("summary.csv", 3));
    assert_same_files(&whole, &part, SWEEP_FILES);
    let run = run_toml(&part);
    assert_eq!(run["run"]["status"].as_str(), Some("complete"));
    assert_eq!(run["run"]["resumed"].as_bool(), Some(true));
    assert!(
        !part.join("resume.toml").exists(),
        "a completed run keeps no resume state"
    );
    // A complete run has nothing to resume.
    let o = wormgear(&["bifurcation", "--resume", part.to_str().unwrap()]);
    assert!(
        !o.status.success() && stderr(&o).contains("not interrupted"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn an_interrupted_parameter_sweep_resumes_to_the_uninterrupted_files() {
    let args = [
        "bifurcation",
        "--sweep",
        "mesh_stiffness_fluctuation=0:0.5:120",
        "--omega",
        "1.3",
        "--both-directions",
        "--settling",
        "fixed",
        "--transient",
        "300",
        "--record",
        "100",
    ];
    let (whole, part) = run_interrupted_and_resumed("presume", &args, "bifurcation", After::Points("summary.csv", 3));
    assert_same_files(&whole, &part, SWEEP_FILES);
}

#[test]
fn an_interrupted_damping_study_resumes_to_the_uninterrupted_files() {
    let args = [
        "damping-study",
        "--values",
        "0.08,0.5",
        "--omega",
        "0.5:1.6",
        "--points",
        "60",
        "--settling",
        "fixed",
        "--transient",
        "300",
        "--record",
        "100",
    ];
    let (whole, part) = run_interrupted_and_resumed(
        "dresume",
        &args,
        "damping-study",
        After::Points("xi_0.5/summary.csv", 3),
    );
    assert_same_files(
        &whole,
        &part,
        &[
            "damping_summary.csv",
            "damping_summary.txt",
            "damping_study.png",
            "damping_study.svg",
            "xi_0.08/summary.csv",
            "xi_0.08/points.csv",
            "xi_0.5/summary.csv",
            "xi_0.5/points.csv",
            "xi_0.5/bifurcations.txt",
        ],
    );
}

#[test]
fn a_regime_map_is_the_same_bytes_on_any_number_of_threads_and_shows_the_seed_phenomena() {
    let run = |threads: &str| {
        let dir = tmp(&format!("map-{threads}"));
        let o = wormgear(&[
            "map",
            "--preset",
            "seed",
            "--omega",
            "1.0:1.8:24",
            "--param",
            "mesh_damping_ratio=0.04:0.12:4",
            "--threads",
            threads,
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        dir
    };
    let (one, two) = (run("1"), run("2"));
    for f in ["map.csv", "map.png", "map.svg"] {
        assert_eq!(
            std::fs::read(one.join(f)).unwrap(),
            std::fs::read(two.join(f)).unwrap(),
            "{f} differs between 1 and 2 threads"
        );
    }
    let (h, rows) = csv(&one.join("map.csv"));
    assert!(h.starts_with("omega,mesh_damping_ratio,branch,start,status,motion,period,impacts_per_period,lyapunov"));
    // 4 columns x 24 omegas x 2 branches, up then down in each column.
    assert_eq!(rows.len(), 4 * 24 * 2);
    assert!(rows[..24].iter().all(|r| r[2] == "up") && rows[24..48].iter().all(|r| r[2] == "down"));
    let motions: std::collections::BTreeSet<&str> = rows.iter().map(|r| r[5].as_str()).collect();
    assert!(
        motions.contains("period-2") && motions.contains("chaotic"),
        "{motions:?}"
    );
    let run = run_toml(&one);
    assert_eq!(run["run"]["status"].as_str(), Some("complete"));
    let map: toml::Table = std::fs::read_to_string(one.join("map.toml")).unwrap().parse().unwrap();
    assert_eq!(map["map"]["parameter"].as_str(), Some("mesh_damping_ratio"));
    assert_eq!(map["run"]["complete"].as_bool(), Some(true));
    assert_eq!(map["run"]["columns_done"].as_integer(), Some(4));
}

#[test]
fn bad_map_arguments_are_clear_errors_that_leave_nothing() {
    let dir = tmp("map-bad");
    let out = dir.join("out");
    let o_ = out.to_str().unwrap();
    for (args, expect) in [
        (
            vec!["--param", "mesh_dampin_ratio=0.1:0.2:3"],
            "did you mean `mesh_damping_ratio`",
        ),
        (vec!["--param", "mesh_damping_ratio=-1:0.2:3"], "must be >= 0"),
        (vec!["--param", "mesh_damping_ratio=0.2,0.1"], "strictly ascending"),
        (vec!["--param", "mesh_damping_ratio=0.1,x"], "not a number"),
        (vec!["--param", "worm_speed=1:2:3"], "--omega"),
        (vec!["--param", "mesh_damping_ratio=0.1:0.2"], "MIN:MAX:POINTS"),
        (
            vec!["--param", "mesh_damping_ratio=0.1:0.2:3", "--record", "1"],
            "--record",
        ),
        (
            vec!["--param", "mesh_damping_ratio=0.1:0.2:3", "--threads", "0"],
            "--threads",
        ),
    ] {
        let mut a = vec!["map", "--omega", "1:1.5:5", "--out", o_];
        a.extend(args);
        let o = wormgear(&a);
        assert!(!o.status.success(), "{a:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expect), "{a:?}: {}", stderr(&o));
        assert!(!out.exists(), "{a:?} left {}", out.display());
    }
}

#[test]
fn a_map_with_diverging_points_reports_them_and_exits_with_3() {
    let dir = tmp("map-diverge");
    let o = wormgear(&[
        "map",
        "--set",
        "mesh_damping_ratio=0.01",
        "--omega",
        "0.5:2.5:6",
        "--param",
        "mesh_stiffness_fluctuation=0.1:0.95:3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("map cells failed"), "{}", stderr(&o));
    let (_, rows) = csv(&dir.join("map.csv"));
    assert_eq!(rows.len(), 3 * 6 * 2);
    let failed: Vec<_> = rows.iter().filter(|r| r[4] != "ok").collect();
    assert!(!failed.is_empty() && failed.iter().all(|r| r[4] == "failed: diverged"));
    // The weak fluctuation runs everywhere; the strong one diverges somewhere.
    assert!(rows.iter().filter(|r| r[1] == "0.1").all(|r| r[4] == "ok"));
    assert!(failed.iter().any(|r| r[1] == "0.95"));
    let run = run_toml(&dir);
    assert_eq!(run["run"]["failed_points"].as_array().map(Vec::len), Some(failed.len()));
}

/// The columns of [`LONG_MAP`], and the omegas of each.
const LONG_MAP_COLUMNS: usize = 24;
const LONG_MAP_OMEGAS: usize = 10;

/// A map of a few seconds: many short columns, so that an interrupt after the first lands
/// part-way on any machine.
const LONG_MAP: &[&str] = &[
    "map",
    "--preset",
    "seed",
    "--omega",
    "1.0:1.8:10",
    "--param",
    "mesh_damping_ratio=0.03:0.12:24",
    "--settling",
    "fixed",
    "--transient",
    "150",
    "--record",
    "50",
];

#[test]
fn sigint_mid_map_keeps_the_complete_columns_and_marks_the_map_partial() {
    let dir = tmp("map-sigint");
    let out = dir.to_str().unwrap();
    // Interrupted once a column is done.
    let o = interrupt(&[LONG_MAP, &["--out", out]].concat(), columns_done(dir.as_path(), 1));
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted: the complete part"), "{}", stderr(&o));
    assert_eq!(run_toml(&dir)["run"]["status"].as_str(), Some("interrupted"));
    let map: toml::Table = std::fs::read_to_string(dir.join("map.toml")).unwrap().parse().unwrap();
    assert_eq!(map["run"]["complete"].as_bool(), Some(false));
    let done = map["run"]["columns_done"].as_integer().unwrap() as usize;
    assert!(
        (1..LONG_MAP_COLUMNS).contains(&done),
        "the map was stopped part-way ({done} columns)"
    );
    // Only whole columns are written: both branches over the whole omega grid.
    let (_, rows) = csv(&dir.join("map.csv"));
    let n = LONG_MAP_OMEGAS;
    assert_eq!(rows.len(), done * 2 * n);
    for column in rows.chunks(2 * n) {
        assert!(column.iter().all(|r| r[1] == column[0][1]));
        assert!(column[..n].iter().all(|r| r[2] == "up") && column[n..].iter().all(|r| r[2] == "down"));
    }
}

#[test]
fn resume_continues_an_interrupted_map_to_the_files_of_an_uninterrupted_run() {
    let (whole, part) = run_interrupted_and_resumed("mresume", LONG_MAP, "map", After::Columns(1));
    assert_same_files(&whole, &part, &["map.csv", "map.png", "map.svg"]);
    // It resumed: the finished columns were taken over, not run again.
    let resumed = run_toml(&part)["run"]["resumed_from"].as_str().unwrap().to_string();
    let k: usize = resumed.split_whitespace().next().unwrap().parse().unwrap();
    assert!(k > 0 && k < LONG_MAP_COLUMNS, "{resumed}");
    assert!(!part.join("resume.toml").exists(), "a complete map keeps no column log");
    assert_eq!(run_toml(&part)["run"]["status"].as_str(), Some("complete"));
    // A complete map is not resumed again, and a resume takes no new settings.
    let o = wormgear(&["map", "--resume", part.to_str().unwrap()]);
    assert!(!o.status.success() && stderr(&o).contains("complete"), "{}", stderr(&o));
    let o = wormgear(&["map", "--resume", part.to_str().unwrap(), "--record", "800"]);
    assert!(
        !o.status.success() && stderr(&o).contains("cannot be used with"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_map_takes_a_list_of_values_one_column_too() {
    for (list, columns) in [("0.06", 1), ("0.05,0.11", 2)] {
        let dir = tmp(&format!("map-list-{columns}"));
        let o = wormgear(&[
            "map",
            "--preset",
            "seed",
            "--omega",
            "1.2:1.6:6",
            "--param",
            &format!("mesh_damping_ratio={list}"),
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let (_, rows) = csv(&dir.join("map.csv"));
        assert_eq!(rows.len(), columns * 6 * 2);
        assert!(dir.join("map.png").exists());
    }
}

#[test]
fn continue_writes_the_branches_the_special_points_the_figure_and_its_record() {
    let dir = tmp("continue");
    let out = dir.to_str().unwrap();
    let o = wormgear(&[
        "continue",
        "--preset",
        "seed",
        "--omega",
        "0.45:0.7",
        "--sweep-points",
        "26",
        "--out",
        out,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = csv(&dir.join("special_points.csv"));
    assert!(
        header.starts_with("kind,omega,branch,period,multiplier_modulus,multiplier_argument,surface,refined_to"),
        "{header}"
    );
    let kinds: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    // The jump's two folds, the grazing below it, and the narrow period-2 window's two
    // period doublings near the upper fold.
    for (kind, n) in [("LP", 2), ("GR", 1), ("PD", 2)] {
        assert_eq!(kinds.iter().filter(|k| **k == kind).count(), n, "{kind}: {kinds:?}");
    }
    let fold_mu: Vec<f64> = rows
        .iter()
        .filter(|r| r[0] == "LP")
        .map(|r| r[4].parse().unwrap())
        .collect();
    assert!(
        fold_mu.iter().all(|m| (m - 1.0).abs() < 1e-5),
        "a fold's multiplier is +1: {fold_mu:?}"
    );
    let (header, rows) = csv(&dir.join("branch.csv"));
    let cols: Vec<&str> = header.split(',').collect();
    for c in [
        "omega",
        "branch",
        "period",
        "kind",
        "stable",
        "xn",
        "xn_min",
        "xn_max",
        "x1",
        "u2_dot",
        "mu1_modulus",
        "mu15_argument",
        "liouville_error",
        "worm_rpm",
        "mesh_hz",
    ] {
        assert!(cols.contains(&c), "branch.csv lacks {c}: {header}");
    }
    let col = |name: &str| cols.iter().position(|c| *c == name).unwrap();
    // Each row's stability is its multipliers': stable exactly when all are inside.
    for r in rows.iter().filter(|r| r[col("kind")].is_empty()) {
        let largest: f64 = r[col("mu1_modulus")].parse().unwrap();
        assert_eq!(r[col("stable")] == "true", largest < 1.0, "{r:?}");
        assert!(r[col("liouville_error")].parse::<f64>().unwrap() < 1e-6);
    }
    for f in [
        "continuation.png",
        "continuation.svg",
        "sweep_points.csv",
        "sweep_summary.csv",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let record = run_toml(&dir);
    let run = record["run"].as_table().unwrap();
    assert_eq!(run["status"].as_str(), Some("complete"));
    assert_eq!(run["run_command"].as_str(), Some("continue"));
    assert_eq!(run["interval"].as_str(), Some("0.45:0.7"));
    assert_eq!(run["special_points"].as_integer(), Some(5));
    assert!(run.contains_key("orbit_rtol") && run["sweep"].as_table().unwrap().contains_key("settling"));
}

#[test]
fn continue_refuses_bad_intervals_and_parameters_before_any_work() {
    for (args, says) in [
        (vec!["--omega", "1.2:0.3"], "MAX must be larger than MIN"),
        (vec!["--omega", "0.3:1.2:100"], "expected MIN:MAX"),
        (vec!["--omega", "-0.3:1.2"], "MIN must be > 0"),
        (
            vec!["--omega", "0.8", "--param", "backlsh=1e-4:2e-4"],
            "unknown parameter",
        ),
        (vec!["--omega", "0.8", "--param", "backlash=-1e-4:2e-4"], "backlash"),
        (vec!["--omega", "0.3:1.2", "--start", "2.0"], "outside the interval"),
        (vec!["--omega", "0.3:1.2", "--step", "1.0"], "--step"),
        (vec!["--omega", "0.3:1.2", "--max-period", "0"], "--max-period"),
    ] {
        let dir = tmp("continue-bad");
        let mut all = vec!["continue", "--out", dir.to_str().unwrap()];
        all.extend(args.iter().copied());
        let o = wormgear(&all);
        assert!(!o.status.success(), "{args:?} ran");
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(!dir.join("branch.csv").exists());
    }
}

/// Issue 29, defects 6 and 7, on the seed preset's headline job. Between the period-16 point
/// at 1.3156 and the first chaotic one at 1.3252 lie points that settle on no period with λ
/// consistent with 0: the accumulation of the period-doubling cascade. 543e885 labelled the
/// first of them quasi-periodic (no torus exists there: the continuation finds no
/// Neimark–Sacker point) and, seeing no period turn directly into chaos, reported no chaos
/// onset ("here not found" against the seed's 1.3). Now they are undetermined, and the onset
/// is reported across them, with a ± that covers them.
#[test]
fn the_seed_presets_chaos_onset_is_found_across_the_cascades_accumulation() {
    let dir = tmp("seed-onset");
    let o = wormgear(&[
        "bifurcation",
        "--preset",
        "seed",
        "--omega",
        "0.1:2.5:1000",
        "--both-directions",
        "--compare-seed",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = std::fs::read_to_string(dir.join("bifurcations.txt")).unwrap();
    let onset = table
        .lines()
        .find(|l| l.trim_start().starts_with("chaos onset") && l.contains(" up "))
        .unwrap_or_else(|| panic!("no chaos onset on the up branch:\n{table}"));
    assert!(
        onset.contains("1.3252")
            && onset.contains("0.0096")
            && onset.contains("period 16 -> chaos (3 unsettled points between)"),
        "{onset}"
    );
    let seed = table
        .lines()
        .find(|l| l.contains("chaos onset") && l.contains("seed"))
        .unwrap();
    assert!(!seed.contains("not found") && seed.contains("here 1.32"), "{seed}");
    let (header, rows) = csv(&dir.join("summary.csv"));
    let col = |name: &str| header.split(',').position(|c| c == name).unwrap();
    let (omega, motion) = (col("omega"), col("motion"));
    assert!(
        rows.iter().all(|r| r[motion] != "quasi-periodic"),
        "no torus on this preset"
    );
    let at_1318: Vec<&Vec<String>> = rows.iter().filter(|r| r[omega].starts_with("1.31801")).collect();
    assert_eq!(at_1318.len(), 2, "both branches");
    assert!(at_1318.iter().all(|r| r[motion] == "undetermined"), "{at_1318:?}");
}

#[test]
fn continue_curves_writes_the_curves_their_codim2_points_the_figure_over_a_map_and_its_record() {
    let dir = tmp("curves");
    let out = dir.to_str().unwrap();
    let o = wormgear(&[
        "continue",
        "--curves",
        "--preset",
        "seed",
        "--omega",
        "0.75:1.9",
        "--param",
        "mesh_damping_ratio=0.02:0.3",
        "--max-period",
        "1",
        "--map",
        "8x4",
        "--out",
        out,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = csv(&dir.join("curves.csv"));
    assert!(
        header
            .starts_with("kind,curve,period,omega,mesh_damping_ratio,worm_rpm,mesh_hz,surface,test_residual,residual"),
        "{header}"
    );
    // One curve: the period doubling that opens the period-2 region at 0.791 and closes it
    // at 1.853, over its turn in the damping; every point on the lower edge or inside.
    assert!(
        rows.iter().all(|r| r[0] == "PD" && r[1] == "0" && r[2] == "1"),
        "{rows:?}"
    );
    let xi: Vec<f64> = rows.iter().map(|r| r[4].parse().unwrap()).collect();
    assert_eq!((xi[0], xi[xi.len() - 1]), (0.02, 0.02));
    assert!(xi.iter().all(|v| (0.02..=0.3).contains(v)));
    assert!(
        rows.iter().all(|r| r[8].parse::<f64>().unwrap() < 1e-8),
        "the test function vanishes on the curve"
    );
    let (header, rows) = csv(&dir.join("codim2_points.csv"));
    assert!(
        header.starts_with("kind,curve,curve_kind,period,omega,mesh_damping_ratio"),
        "{header}"
    );
    let turn = rows.iter().find(|r| r[0] == "TP").expect("the turn in xi_p");
    assert!(turn.iter().any(|f| f == "max mesh_damping_ratio"), "{turn:?}");
    let top: f64 = turn[5].parse().unwrap();
    assert!(
        xi.iter().all(|v| *v <= top + 1e-9) && (0.1..0.3).contains(&top),
        "{top}"
    );
    assert_eq!(rows.iter().filter(|r| r[0] == "EP").count(), 2);
    let (_, cells) = csv(&dir.join("map.csv"));
    assert_eq!(cells.len(), 8 * 4 * 2);
    for f in ["curves.png", "curves.svg", "curve_endings.csv"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let record = run_toml(&dir);
    let run = record["run"].as_table().unwrap();
    assert_eq!(run["status"].as_str(), Some("complete"));
    // The record's kind (the command line is beside it, whole).
    assert_eq!(run["run_command"].as_str(), Some("curves"));
    assert_eq!(run["x_interval"].as_str(), Some("0.75:1.9"));
    assert_eq!(run["y"].as_str(), Some("mesh_damping_ratio"));
    assert_eq!(run["curves"].as_integer(), Some(1));
    assert_eq!(run["map"].as_str(), Some("8x4"));
    let printed = String::from_utf8_lossy(&o.stdout);
    assert!(printed.contains("1 curve,"), "{printed}");
}

#[test]
fn continue_curves_refuses_bad_planes_and_maps_before_any_work() {
    for (args, says) in [
        (vec!["--omega", "0.3:1.2"], "--curves needs --param"),
        (
            vec!["--omega", "0.3:1.2", "--param", "mesh_damping_ratio"],
            "expected NAME=MIN:MAX",
        ),
        (
            vec!["--omega", "0.3:1.2", "--param", "mesh_damping_ratio=0.5:0.1"],
            "MAX must be larger",
        ),
        (
            vec!["--omega", "0.3:1.2", "--param", "mesh_damping_ratio=-0.5:0.1"],
            "mesh_damping_ratio",
        ),
        (
            vec!["--omega", "0.3:1.2", "--param", "no_such=0.1:0.5"],
            "unknown parameter",
        ),
        (
            vec!["--omega", "0.3:1.2", "--param", "worm_speed=10:20"],
            "use the omega axis",
        ),
        (
            vec![
                "--omega",
                "0.3:1.2",
                "--param",
                "mesh_damping_ratio=0.1:0.5",
                "--map",
                "1x5",
            ],
            "--map",
        ),
        (
            vec![
                "--omega",
                "0.3:1.2",
                "--param",
                "mesh_damping_ratio=0.1:0.5",
                "--map",
                "ten",
            ],
            "--map",
        ),
        (
            vec![
                "--omega",
                "0.3:1.2",
                "--param",
                "mesh_damping_ratio=0.1:0.5",
                "--curve-points",
                "1",
            ],
            "--curve-points 1 must be >= 2",
        ),
        (
            vec![
                "--omega",
                "0.3:1.2",
                "--param",
                "mesh_damping_ratio=0.1:0.5",
                "--along",
                "backlash=1e-4:2e-4",
            ],
            "with --along it is the plane's fixed omega",
        ),
    ] {
        let dir = tmp("curves-bad");
        let mut all = vec![
            "continue",
            "--curves",
            "--preset",
            "seed",
            "--out",
            dir.to_str().unwrap(),
        ];
        all.extend(args.iter().copied());
        let o = wormgear(&all);
        assert!(!o.status.success(), "{args:?} ran");
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(!dir.join("curves.csv").exists());
    }
}

#[test]
fn margins_writes_each_boundarys_distance_and_what_keeps_the_speed_range_free() {
    let dir = tmp("margins");
    let out = dir.to_str().unwrap();
    // The preset's operating point: omega = 1.2, xi_p = 0.08 (on the period-2 branch).
    let o = wormgear(&[
        "margins",
        "--preset",
        "seed",
        "--param",
        "mesh_damping_ratio=0.02:0.3",
        "--omega",
        "0.45:1.9",
        "--max-period",
        "1",
        "--out",
        out,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = csv(&dir.join("margins.csv"));
    assert_eq!(
        header,
        "kind,along,side,value,distance,unit,worm_rpm,distance_rpm,period,surface,detail"
    );
    let row = |kind: &str, along: &str, side: &str| {
        rows.iter()
            .find(|r| r[0] == kind && r[1] == along && r[2] == side)
            .unwrap_or_else(|| panic!("no {kind} {along} {side}: {rows:?}"))
    };
    // The next doubling above 1.2 along omega, in omega and in rpm, positive distances.
    let pd = row("period doubling", "omega", "above");
    let (v, d): (f64, f64) = (pd[3].parse().unwrap(), pd[4].parse().unwrap());
    assert!(v > 1.2 && (d - (v - 1.2)).abs() < 1e-12, "{pd:?}");
    assert!(pd[7].parse::<f64>().unwrap() > 0.0);
    // Along the damping at omega = 1.2.
    let along = row("period doubling", "mesh_damping_ratio", "below");
    assert!(along[3].parse::<f64>().unwrap() < 0.08 && along[5] == "1");
    // The range answers: no doubling anywhere on 0.45-1.9 above the PD curve's turn.
    let free = row("period doubling", "range", "free above");
    let top: f64 = free[3].parse().unwrap();
    assert!((0.15..0.25).contains(&top), "{free:?}");
    assert!(
        free[10].contains("keeps omega 0.45:1.9 free of period doubling"),
        "{free:?}"
    );
    // The torus curves of the box (the period-1 branch's torus points near the jump).
    assert!(row("torus", "range", "free above")[10].contains("keeps omega 0.45:1.9 free of torus"));
    for f in ["curves.csv", "codim2_points.csv", "curves.png", "run.toml"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let record = run_toml(&dir);
    assert_eq!(record["run"]["run_command"].as_str(), Some("margins"));
    assert_eq!(record["run"]["value"].as_float(), Some(0.08));
    assert!(String::from_utf8_lossy(&o.stdout).contains("free of period doubling: mesh_damping_ratio > "));
}

#[test]
fn margins_refuse_bad_input_before_any_work() {
    for (args, says) in [
        (vec!["--param", "no_such"], "unknown parameter"),
        (vec!["--param", "mesh_damping_ratio=0.1:0.5"], "outside the box"),
        (
            vec!["--param", "mesh_damping_ratio", "--omega", "1.5:2.5"],
            "outside the box",
        ),
        (vec!["--param", "mesh_damping_ratio=0.5:0.1"], "MAX must be larger"),
        (vec!["--param", "worm_speed"], "use the omega axis"),
        (
            vec!["--param", "mesh_damping_ratio", "--set", "mesh_damping_ratio=0"],
            "give the range",
        ),
    ] {
        let dir = tmp("margins-bad");
        let mut all = vec!["margins", "--preset", "seed", "--out", dir.to_str().unwrap()];
        all.extend(args.iter().copied());
        let o = wormgear(&all);
        assert!(!o.status.success(), "{args:?} ran");
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(!dir.join("margins.csv").exists());
    }
}

#[test]
fn calibrate_fits_the_free_parameters_and_writes_the_preset_targets_and_sensitivities() {
    let dir = tmp("calibrate");
    let out = dir.to_str().unwrap();
    // The seed preset's own doublings at xi_p = 0.08 (0.865051, 1.789034 on its period-1
    // branch), fitted back from xi_p = 0.088: a one-parameter fit.
    let o = wormgear(&[
        "calibrate",
        "--preset",
        "seed",
        "--hold",
        "mesh_stiffness_fluctuation=0.2",
        "--set",
        "mesh_damping_ratio=0.088",
        "--target",
        "pd=0.8650512",
        "--target",
        "pd#2=1.789034",
        "--free",
        "mesh_damping_ratio:0.04:0.16",
        "--omega",
        "0.7:1.9",
        "--tolerance",
        "1e-6",
        "--out",
        out,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = csv(&dir.join("free_parameters.csv"));
    assert_eq!(header, "name,unit,start,fitted,lower,upper,active");
    let fitted: f64 = rows[0][3].parse().unwrap();
    assert!((fitted - 0.08).abs() < 1e-5, "{rows:?}");
    assert_eq!(rows[0][2], "0.088");
    let (header, rows) = csv(&dir.join("targets.csv"));
    assert_eq!(header, "kind,order,target,achieved,residual");
    assert_eq!((rows[0][0].as_str(), rows[1][1].as_str()), ("pd", "2"));
    assert!(
        rows.iter().all(|r| r[4].parse::<f64>().unwrap().abs() < 1e-6),
        "{rows:?}"
    );
    let (header, _) = csv(&dir.join("sensitivity.csv"));
    assert_eq!(header, "kind,order,mesh_damping_ratio");
    // The fitted parameter file loads back and gives the same points.
    let preset = std::fs::read_to_string(dir.join("calibrated.toml")).unwrap();
    assert!(preset.starts_with("# Fitted by `wormgear calibrate`") && preset.contains("converged"));
    let record = run_toml(&dir);
    assert_eq!(record["run"]["run_command"].as_str(), Some("calibrate"));
    assert_eq!(record["run"]["converged"].as_bool(), Some(true));
    let back = tmp("calibrate-back");
    let o = wormgear(&[
        "continue",
        "--params",
        dir.join("calibrated.toml").to_str().unwrap(),
        "--omega",
        "0.7:1.9",
        "--max-period",
        "1",
        "--sweep-points",
        "0",
        "--out",
        back.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (_, sp) = csv(&back.join("special_points.csv"));
    let pd: Vec<f64> = sp
        .iter()
        .filter(|r| r[0] == "PD")
        .map(|r| r[1].parse().unwrap())
        .collect();
    assert!(
        (pd[0] - 0.8650512).abs() < 1e-5 && (pd[1] - 1.789034).abs() < 1e-5,
        "{pd:?}"
    );
}

#[test]
fn calibrate_refuses_bad_input_before_any_work() {
    for (args, says) in [
        (
            vec!["--target", "bogus=0.5", "--free", "mesh_damping_ratio"],
            "unknown kind",
        ),
        (
            vec!["--target", "pd", "--free", "mesh_damping_ratio"],
            "expected KIND[#N]=OMEGA",
        ),
        (
            vec![
                "--target",
                "pd=0.9",
                "--target",
                "pd#1=0.8",
                "--free",
                "mesh_damping_ratio",
            ],
            "targeted twice",
        ),
        (vec!["--target", "pd=0.9", "--free", "no_such"], "unknown parameter"),
        (
            vec![
                "--target",
                "pd=0.9",
                "--free",
                "mesh_damping_ratio",
                "--hold",
                "mesh_damping_ratio=0.1",
            ],
            "both free and held",
        ),
        (
            vec!["--target", "pd=0.9", "--free", "mesh_damping_ratio:0.1:0.2"],
            "exclude the start",
        ),
        (
            vec!["--target", "pd=3.0", "--free", "mesh_damping_ratio"],
            "must lie inside omega",
        ),
    ] {
        let dir = tmp("calibrate-bad");
        let mut all = vec!["calibrate", "--preset", "seed", "--out", dir.to_str().unwrap()];
        all.extend(args.iter().copied());
        let o = wormgear(&all);
        assert!(!o.status.success(), "{args:?} ran");
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
        assert!(!dir.join("calibrated.toml").exists());
    }
}

#[test]
fn curves_are_the_same_bytes_on_one_and_three_threads() {
    let run = |threads: &str| {
        let dir = tmp(&format!("curves-threads-{threads}"));
        let o = Command::new(env!("CARGO_BIN_EXE_wormgear"))
            .args([
                "continue",
                "--curves",
                "--preset",
                "seed",
                "--omega",
                "0.55:0.7",
                "--param",
                "mesh_damping_ratio=0.02:0.3",
                "--max-period",
                "1",
                "--map",
                "5x3",
                "--out",
                dir.to_str().unwrap(),
            ])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        dir
    };
    let (one, three) = (run("1"), run("3"));
    for f in ["curves.csv", "codim2_points.csv", "curve_endings.csv", "map.csv"] {
        assert_eq!(
            std::fs::read(one.join(f)).unwrap(),
            std::fs::read(three.join(f)).unwrap(),
            "{f}"
        );
    }
}
